// "matc: Show Node Graph": one webview panel beside the editor with the SVG the
// server's matc.showGraph draws. It redraws when its document is saved, follows
// the active .mat editor (documentPanel.ts), and reveals a node's line when the
// node is clicked.
import * as path from "path";
import * as vscode from "vscode";
import { DocumentPanel, NOT_RUNNING, allowRoots, folderOf, newNonce, revealLine, workspaceFolders } from "./documentPanel";
import { ToPage, graphHtml, isGraphView, isReveal } from "./graphView";

/** Asks the server for `matc.showGraph` of a document URI with node locations;
 * undefined when no server is running. */
export type GraphRequest = (source: string) => Promise<unknown> | undefined;

export class GraphPanel extends DocumentPanel<ToPage, ToPage> {
  static readonly viewType = "matc.graph";

  constructor(private readonly request: GraphRequest) {
    super(GraphPanel.viewType);
    this.listen(
      vscode.workspace.onDidSaveTextDocument((document) => {
        if (this.shows(document.uri)) {
          void this.refresh();
        }
      }),
    );
  }

  protected title(source: vscode.Uri): string {
    return `Graph: ${path.posix.basename(source.path)}`;
  }

  protected webviewOptions(source: vscode.Uri): vscode.WebviewPanelOptions & vscode.WebviewOptions {
    // Scripts for zoom and click-to-reveal; resources only for texture thumbnails.
    return { enableScripts: true, enableForms: false, localResourceRoots: GraphPanel.roots(source) };
  }

  protected html(webview: vscode.Webview): string {
    return graphHtml(null, newNonce(), webview.cspSource);
  }

  protected followed(panel: vscode.WebviewPanel, source: vscode.Uri): void {
    allowRoots(panel, GraphPanel.roots(source));
  }

  /** The diagram, or why there is none. */
  protected async ask(source: vscode.Uri): Promise<ToPage> {
    const title = path.posix.basename(source.path);
    const pending = this.request(source.toString());
    if (!pending) {
      return { type: "error", title, message: NOT_RUNNING };
    }
    try {
      const result = await pending;
      if (isGraphView(result)) {
        return { type: "graph", title, source: source.toString(), ...result, imageBase: this.imageBase(source) };
      }
      return { type: "error", title, message: GraphPanel.noGraph(source) };
    } catch (error) {
      const detail = error instanceof Error ? error.message : String(error);
      return { type: "error", title, message: `matc: matc.showGraph failed: ${detail}` };
    }
  }

  protected present(_panel: vscode.WebviewPanel, _source: vscode.Uri, answer: ToPage): ToPage {
    return answer;
  }

  private imageBase(source: vscode.Uri): string | undefined {
    const folder = folderOf(source);
    if (!this.panel || !folder) {
      return undefined;
    }
    return `${this.panel.webview.asWebviewUri(folder).toString()}/`;
  }

  /** The server answers null for both; the Problems panel tells them apart. */
  static noGraph(source: vscode.Uri): string {
    const name = path.posix.basename(source.path);
    const errors = vscode.languages
      .getDiagnostics(source)
      .filter((d) => d.severity === vscode.DiagnosticSeverity.Error).length;
    if (errors > 0) {
      return `matc: ${name} does not compile (${errors} error${errors === 1 ? "" : "s"}; see the Problems panel).`;
    }
    return (
      `matc: the server drew no diagram for ${name}: it does not compile, or Graphviz's ` +
      "`dot` is missing (Debian: apt-get install graphviz)."
    );
  }

  protected received(message: unknown): void {
    if (isReveal(message)) {
      void revealLine(vscode.Uri.parse(message.source), message.line);
    }
  }

  private static roots(source: vscode.Uri): vscode.Uri[] {
    const folder = folderOf(source);
    return folder ? [folder, ...workspaceFolders()] : workspaceFolders();
  }
}
