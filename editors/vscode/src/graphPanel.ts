// "matc: Show Node Graph": one webview panel beside the editor with the SVG the
// server's matc.showGraph draws. It redraws when its document is saved, follows
// the active .mat editor, and reveals a node's line when the node is clicked.
import * as crypto from "crypto";
import * as path from "path";
import * as vscode from "vscode";
import { FromPage, ToPage, graphHtml, isGraphView, isReveal } from "./graphView";

/** Asks the server for `matc.showGraph` of a document URI with node locations;
 * undefined when no server is running. */
export type GraphRequest = (source: string) => Promise<unknown> | undefined;

export class GraphPanel implements vscode.Disposable {
  static readonly viewType = "matc.graph";
  private panel: vscode.WebviewPanel | undefined;
  private source: vscode.Uri | undefined;
  private latest: ToPage | undefined; // re-sent whenever the page (re)loads
  private generation = 0; // answers to older requests are dropped
  private readonly disposables: vscode.Disposable[];

  constructor(private readonly request: GraphRequest) {
    this.disposables = [
      vscode.workspace.onDidSaveTextDocument((document) => {
        if (this.panel && document.uri.toString() === this.source?.toString()) {
          void this.refresh();
        }
      }),
      vscode.window.onDidChangeActiveTextEditor((editor) => {
        // Only another document: revealing a node focuses the shown one again.
        const uri = editor?.document.uri;
        if (this.panel && editor?.document.languageId === "mat" && uri?.toString() !== this.source?.toString()) {
          void this.follow(editor.document.uri);
        }
      }),
    ];
  }

  /** Opens (or reveals) the panel on `source`'s diagram. */
  async show(source: vscode.Uri): Promise<void> {
    if (this.panel) {
      this.panel.reveal(undefined, true);
    } else {
      this.panel = this.create(source);
    }
    await this.follow(source);
  }

  private create(source: vscode.Uri): vscode.WebviewPanel {
    const panel = vscode.window.createWebviewPanel(
      GraphPanel.viewType,
      GraphPanel.title(source),
      { viewColumn: vscode.ViewColumn.Beside, preserveFocus: true },
      // Scripts for zoom and click-to-reveal; resources only for texture thumbnails.
      { enableScripts: true, enableForms: false, localResourceRoots: GraphPanel.roots(source) },
    );
    const nonce = crypto.randomBytes(18).toString("base64");
    panel.webview.html = graphHtml(null, nonce, panel.webview.cspSource);
    panel.webview.onDidReceiveMessage((message: FromPage) => this.received(message));
    panel.onDidDispose(() => {
      this.panel = undefined;
      this.latest = undefined;
    });
    return panel;
  }

  private async follow(source: vscode.Uri): Promise<void> {
    this.source = source;
    if (this.panel) {
      this.panel.title = GraphPanel.title(source);
      const roots = GraphPanel.roots(source);
      const known = this.panel.webview.options.localResourceRoots ?? [];
      if (!roots.every((r) => known.some((k) => k.toString() === r.toString()))) {
        this.panel.webview.options = { ...this.panel.webview.options, localResourceRoots: roots };
      }
    }
    await this.refresh();
  }

  /** Asks the server again and posts the diagram, or why there is none. */
  async refresh(): Promise<void> {
    const source = this.source;
    if (!source || !this.panel) {
      return;
    }
    const generation = ++this.generation;
    const message = await this.draw(source);
    if (generation === this.generation && this.panel) {
      this.latest = message;
      void this.panel.webview.postMessage(message);
    }
  }

  private async draw(source: vscode.Uri): Promise<ToPage> {
    const title = path.posix.basename(source.path);
    const pending = this.request(source.toString());
    if (!pending) {
      return { type: "error", title, message: "matc: the language server is not running (see the matc output channel)." };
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

  private imageBase(source: vscode.Uri): string | undefined {
    if (!this.panel || source.scheme !== "file") {
      return undefined;
    }
    const folder = vscode.Uri.file(path.dirname(source.fsPath));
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

  private received(message: FromPage): void {
    if (message?.type === "ready" && this.latest && this.panel) {
      void this.panel.webview.postMessage(this.latest);
    } else if (isReveal(message)) {
      void GraphPanel.reveal(vscode.Uri.parse(message.source), message.line);
    }
  }

  /** Selects `line` of `source` in the editor that shows it (or the first column). */
  static async reveal(source: vscode.Uri, line: number): Promise<void> {
    const document = await vscode.workspace.openTextDocument(source);
    const range = document.lineAt(Math.max(0, Math.min(line, document.lineCount - 1))).range;
    const shown = vscode.window.visibleTextEditors.find((e) => e.document.uri.toString() === source.toString());
    const editor = await vscode.window.showTextDocument(document, {
      viewColumn: shown?.viewColumn ?? vscode.ViewColumn.One,
      selection: new vscode.Selection(range.start, range.end),
      preserveFocus: false,
    });
    editor.revealRange(range, vscode.TextEditorRevealType.InCenterIfOutsideViewport);
  }

  private static title(source: vscode.Uri): string {
    return `Graph: ${path.posix.basename(source.path)}`;
  }

  private static roots(source: vscode.Uri): vscode.Uri[] {
    const folders = (vscode.workspace.workspaceFolders ?? []).map((f) => f.uri);
    return source.scheme === "file" ? [vscode.Uri.file(path.dirname(source.fsPath)), ...folders] : folders;
  }

  dispose(): void {
    this.panel?.dispose();
    this.disposables.forEach((d) => d.dispose());
  }
}
