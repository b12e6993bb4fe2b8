// One webview panel beside the editor that shows one .mat document at a time:
// the life cycle "Show Node Graph" (graphPanel.ts) and "Open 3D Preview"
// (previewPanel.ts) share. This class opens or reveals the panel, follows the
// active .mat editor, asks again on `refresh()` and drops answers that a newer
// request overtook, re-sends the latest message when the page (re)loads, and
// disposes. A subclass says what the page is, what to ask the server, what
// the page's other messages do, and when to refresh.
import * as crypto from "crypto";
import * as path from "path";
import * as vscode from "vscode";

export const NOT_RUNNING = "matc: the language server is not running (see the matc output channel).";

/** A new nonce for each page's CSP. */
export function newNonce(): string {
  return crypto.randomBytes(18).toString("base64");
}

/** The folder of a file: document, where its textures are; none for other schemes. */
export function folderOf(source: vscode.Uri): vscode.Uri | undefined {
  return source.scheme === "file" ? vscode.Uri.file(path.dirname(source.fsPath)) : undefined;
}

export function workspaceFolders(): vscode.Uri[] {
  return (vscode.workspace.workspaceFolders ?? []).map((f) => f.uri);
}

/** Sets the panel's resource roots to `wanted` when one is missing; a panel that
 * has them all keeps its options untouched. */
export function allowRoots(panel: vscode.WebviewPanel, wanted: vscode.Uri[]): void {
  const known = panel.webview.options.localResourceRoots ?? [];
  if (!wanted.every((r) => known.some((k) => k.toString() === r.toString()))) {
    panel.webview.options = { ...panel.webview.options, localResourceRoots: wanted };
  }
}

/** Selects `line` (0-based) of `source` in the editor that shows it (or the first column). */
export async function revealLine(source: vscode.Uri, line: number): Promise<void> {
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

/** `Answer` is what `ask` gets from the server, `Message` what the page is sent
 * for it (and for anything else the subclass posts). */
export abstract class DocumentPanel<Answer, Message> implements vscode.Disposable {
  private current: vscode.WebviewPanel | undefined;
  private shown: vscode.Uri | undefined;
  private latest: Message | undefined; // re-sent whenever the page (re)loads
  private generation = 0; // answers to older requests are dropped
  private readonly listeners: vscode.Disposable[] = [];

  protected constructor(private readonly viewType: string) {
    this.listen(
      vscode.window.onDidChangeActiveTextEditor((editor) => {
        // Only another document: revealing a line focuses the shown one again.
        if (this.current && editor?.document.languageId === "mat" && !this.shows(editor.document.uri)) {
          void this.follow(editor.document.uri);
        }
      }),
    );
  }

  /** The panel's title for `source`. */
  protected abstract title(source: vscode.Uri): string;
  /** What the page may do and load, fixed when the panel opens on `source`. */
  protected abstract webviewOptions(source: vscode.Uri): vscode.WebviewPanelOptions & vscode.WebviewOptions;
  /** The page, once per panel: it shows messages as they come. */
  protected abstract html(webview: vscode.Webview): string;
  /** Asks the server about `source`; an answer, never a rejection. */
  protected abstract ask(source: vscode.Uri): Promise<Answer>;
  /** The message for the current answer, made only once it is known not to be stale. */
  protected abstract present(panel: vscode.WebviewPanel, source: vscode.Uri, answer: Answer): Message;
  /** A message from the page other than "ready" (which this class answers); the page is not trusted. */
  protected abstract received(message: unknown): void;
  /** After the panel has turned to `source`, before it asks about it. */
  protected followed(_panel: vscode.WebviewPanel, _source: vscode.Uri): void {}

  protected get panel(): vscode.WebviewPanel | undefined {
    return this.current;
  }

  /** The document shown (or last shown, once the panel is closed). */
  protected get source(): vscode.Uri | undefined {
    return this.shown;
  }

  /** Whether the open panel shows `uri`. */
  protected shows(uri: vscode.Uri): boolean {
    return this.current !== undefined && uri.toString() === this.shown?.toString();
  }

  /** Disposed with the panel manager. */
  protected listen(...disposables: vscode.Disposable[]): void {
    this.listeners.push(...disposables);
  }

  /** Posts to the page, if the panel is still open. */
  protected post(message: Message): void {
    void this.current?.webview.postMessage(message);
  }

  /** Run when the panel closes (the user's or `dispose`). */
  protected closed(): void {}

  /** Opens (or reveals) the panel on `source`. */
  async show(source: vscode.Uri): Promise<void> {
    if (this.current) {
      this.current.reveal(undefined, true);
    } else {
      this.current = this.open(source);
    }
    await this.follow(source);
  }

  private open(source: vscode.Uri): vscode.WebviewPanel {
    const panel = vscode.window.createWebviewPanel(
      this.viewType,
      this.title(source),
      { viewColumn: vscode.ViewColumn.Beside, preserveFocus: true },
      this.webviewOptions(source),
    );
    panel.webview.html = this.html(panel.webview);
    panel.webview.onDidReceiveMessage((message: unknown) => {
      if (isReady(message)) {
        if (this.latest && this.current) void this.current.webview.postMessage(this.latest);
      } else {
        this.received(message);
      }
    });
    panel.onDidDispose(() => {
      this.current = undefined;
      this.latest = undefined;
      this.closed();
    });
    return panel;
  }

  private async follow(source: vscode.Uri): Promise<void> {
    this.shown = source;
    if (this.current) {
      this.current.title = this.title(source);
      this.followed(this.current, source);
    }
    await this.refresh();
  }

  /** Asks the server again and posts what it answers, unless a newer request
   * was made meanwhile or the panel closed. */
  async refresh(): Promise<void> {
    const source = this.shown;
    if (!source || !this.current) {
      return;
    }
    const generation = ++this.generation;
    const answer = await this.ask(source);
    if (generation === this.generation && this.current) {
      this.latest = this.present(this.current, source, answer);
      void this.current.webview.postMessage(this.latest);
    }
  }

  dispose(): void {
    this.current?.dispose();
    this.listeners.forEach((d) => d.dispose());
  }
}

/** The page's first message after each (re)load. */
function isReady(message: unknown): boolean {
  return typeof message === "object" && message !== null && (message as { type?: unknown }).type === "ready";
}
