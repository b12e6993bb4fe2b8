// "matc: Open 3D Preview": one webview panel beside the editor running the
// viewer of `matc view` on the shader the server compiles from the document's
// text as edited (matc.viewDocument), redrawn ~150 ms after each edit and
// following the active .mat editor. Meshes come from matc.viewMesh; the page's
// "Save…" asks where to write the shader; a line link reveals the line.
import * as crypto from "crypto";
import * as path from "path";
import * as vscode from "vscode";
import { GraphPanel } from "./graphPanel";
import {
  Program,
  ToPage,
  ViewDocument,
  fromPage,
  isProgram,
  isViewDocument,
  mapProgramUrls,
  mapSamplerUrls,
  previewHtml,
  problemDocument,
  samplerUrls,
} from "./previewView";

/** Runs one of the server's commands; undefined when no server is running. */
export type ServerRequest = (command: string, args: unknown[]) => Promise<unknown> | undefined;

/** How long typing must pause before the preview asks the server again. */
export const EDIT_DELAY_MS = 150;

const NOT_RUNNING = "matc: the language server is not running (see the matc output channel).";

export class PreviewPanel implements vscode.Disposable {
  static readonly viewType = "matc.preview";
  private panel: vscode.WebviewPanel | undefined;
  private source: vscode.Uri | undefined;
  private latest: ToPage | undefined; // re-sent whenever the page (re)loads
  private generation = 0; // answers to older requests are dropped
  private timer: ReturnType<typeof setTimeout> | undefined;
  private readonly meshes = new Map<string, string>(); // name -> base64, for reloaded pages
  private readonly disposables: vscode.Disposable[];
  private readonly textureWatcher = vscode.workspace.createFileSystemWatcher(
    "**/*.{png,jpg,jpeg,bmp,gif,tga,tif,tiff,webp}",
  );
  private textureFiles = new Set<string>(); // fsPaths the shown document reads

  constructor(
    private readonly request: ServerRequest,
    private readonly extensionUri: vscode.Uri,
  ) {
    this.disposables = [
      vscode.workspace.onDidChangeTextDocument((event) => {
        if (this.shows(event.document.uri)) this.later();
      }),
      // The text is unchanged, but a texture the file names may have appeared.
      vscode.workspace.onDidSaveTextDocument((document) => {
        if (this.shows(document.uri)) this.later();
      }),
      // A texture the shown document reads changed on disk: ask again; its URL now
      // carries the new stamp, so the page loads it anew (it caches textures by URL).
      this.textureWatcher,
      this.textureWatcher.onDidChange((uri) => this.textureChanged(uri)),
      this.textureWatcher.onDidCreate((uri) => this.textureChanged(uri)),
      vscode.window.onDidChangeActiveTextEditor((editor) => {
        // Only another document: revealing a line focuses the shown one again.
        if (this.panel && editor?.document.languageId === "mat" && !this.shows(editor.document.uri)) {
          void this.follow(editor.document.uri);
        }
      }),
    ];
  }

  /** Opens (or reveals) the panel on `source`. */
  async show(source: vscode.Uri): Promise<void> {
    if (this.panel) {
      this.panel.reveal(undefined, true);
    } else {
      this.panel = this.create(source);
    }
    await this.follow(source);
  }

  private textureChanged(uri: vscode.Uri): void {
    if (this.panel && this.textureFiles.has(uri.fsPath)) this.later();
  }

  private shows(uri: vscode.Uri): boolean {
    return this.panel !== undefined && uri.toString() === this.source?.toString();
  }

  private get viewer(): vscode.Uri {
    return vscode.Uri.joinPath(this.extensionUri, "dist", "viewer");
  }

  private create(source: vscode.Uri): vscode.WebviewPanel {
    const panel = vscode.window.createWebviewPanel(
      PreviewPanel.viewType,
      PreviewPanel.title(source),
      { viewColumn: vscode.ViewColumn.Beside, preserveFocus: true },
      // The viewer's script and style, and the textures: nothing else loads.
      { enableScripts: true, enableForms: false, localResourceRoots: this.roots(source, []) },
    );
    const { webview } = panel;
    webview.html = previewHtml({
      nonce: crypto.randomBytes(18).toString("base64"),
      cspSource: webview.cspSource,
      scriptUri: webview.asWebviewUri(vscode.Uri.joinPath(this.viewer, "viewer.js")).toString(),
      styleUri: webview.asWebviewUri(vscode.Uri.joinPath(this.viewer, "viewer.css")).toString(),
    });
    webview.onDidReceiveMessage((message: unknown) => this.received(message));
    panel.onDidDispose(() => {
      this.panel = undefined;
      this.latest = undefined;
      clearTimeout(this.timer);
    });
    return panel;
  }

  private async follow(source: vscode.Uri): Promise<void> {
    this.source = source;
    if (this.panel) {
      this.panel.title = PreviewPanel.title(source);
    }
    await this.refresh();
  }

  private later(): void {
    clearTimeout(this.timer);
    this.timer = setTimeout(() => {
      this.timer = undefined;
      void this.refresh();
    }, EDIT_DELAY_MS);
  }

  /** Asks the server for the document and posts it; one that does not compile
   * goes too: the page shows its diagnostics over the last good shader. */
  async refresh(): Promise<void> {
    const source = this.source;
    if (!source || !this.panel) {
      return;
    }
    const generation = ++this.generation;
    const document = await this.compile(source);
    if (generation === this.generation && this.panel) {
      this.latest = { type: "document", document: this.forPage(this.panel, source, document) };
      void this.panel.webview.postMessage(this.latest);
    }
  }

  private async compile(source: vscode.Uri): Promise<ViewDocument> {
    const file = path.posix.basename(source.path);
    const pending = this.request("matc.viewDocument", [source.toString()]);
    if (!pending) {
      return problemDocument(file, NOT_RUNNING);
    }
    try {
      const result = await pending;
      if (isViewDocument(result)) {
        return result;
      }
      return problemDocument(file, "matc: the server's matc.viewDocument answer is not a matc-view document (an older matc?).");
    } catch (error) {
      const detail = error instanceof Error ? error.message : String(error);
      return problemDocument(file, `matc: matc.viewDocument failed: ${detail}`);
    }
  }

  /** The document with file: texture URIs as webview URIs, their folders
   * allowed as resource roots first. */
  private forPage(panel: vscode.WebviewPanel, source: vscode.Uri, document: ViewDocument): ViewDocument {
    const files = samplerUrls(document).filter((url) => url.startsWith("file:"));
    this.textureFiles = new Set(files.map((url) => vscode.Uri.parse(url).fsPath));
    this.allowFolders(panel, source, files);
    return mapSamplerUrls(document, (url) => this.webviewUrl(panel, url));
  }

  private roots(source: vscode.Uri, textureFolders: vscode.Uri[]): vscode.Uri[] {
    const folders = (vscode.workspace.workspaceFolders ?? []).map((f) => f.uri);
    const beside = source.scheme === "file" ? [vscode.Uri.file(path.dirname(source.fsPath))] : [];
    const all = [this.viewer, ...beside, ...textureFolders, ...folders];
    return all.filter((uri, i) => all.findIndex((other) => other.toString() === uri.toString()) === i);
  }

  private received(raw: unknown): void {
    const message = fromPage(raw);
    if (!message || !this.panel) {
      return;
    }
    if (message.type === "ready" && this.latest) {
      void this.panel.webview.postMessage(this.latest);
    } else if (message.type === "mesh") {
      void this.answerMesh(message.name);
    } else if (message.type === "node") {
      void this.answerNode(message.material, message.name);
    } else if (message.type === "saveShader") {
      void this.saveShader(message.name, message.text);
    } else if (message.type === "reveal" && this.source) {
      void GraphPanel.reveal(this.source, message.line - 1);
    }
  }

  /** A node preview's program, which documents leave out, from the text as edited. */
  private async answerNode(material: string, name: string): Promise<void> {
    const source = this.source;
    const panel = this.panel;
    if (!source || !panel) {
      return;
    }
    const pending = this.request("matc.viewNode", [source.toString(), { material, name }]);
    let answer: ToPage;
    if (!pending) {
      answer = { type: "node", material, name, error: NOT_RUNNING };
    } else {
      try {
        const program = await pending;
        answer = isProgram(program)
          ? { type: "node", material, name, program: this.programForPage(panel, source, program) }
          : { type: "node", material, name, program: null };
      } catch (error) {
        const detail = error instanceof Error ? error.message : String(error);
        answer = { type: "node", material, name, error: `matc: matc.viewNode failed: ${detail}` };
      }
    }
    void this.panel?.webview.postMessage(answer);
  }

  private programForPage(panel: vscode.WebviewPanel, source: vscode.Uri, program: Program): Program {
    const files = program.samplers.map((s) => s.url).filter((url) => url.startsWith("file:"));
    this.allowFolders(panel, source, files);
    return mapProgramUrls(program, (url) => this.webviewUrl(panel, url));
  }

  private webviewUrl(panel: vscode.WebviewPanel, url: string): string {
    return url.startsWith("file:") ? panel.webview.asWebviewUri(vscode.Uri.parse(url)).toString() : url;
  }

  /** Lets the page load the textures at `files` (file: URIs). */
  private allowFolders(panel: vscode.WebviewPanel, source: vscode.Uri, files: string[]): void {
    const folders = files.map((url) => vscode.Uri.file(path.dirname(vscode.Uri.parse(url).fsPath)));
    const wanted = this.roots(source, folders);
    const known = panel.webview.options.localResourceRoots ?? [];
    if (!wanted.every((r) => known.some((k) => k.toString() === r.toString()))) {
      panel.webview.options = { ...panel.webview.options, localResourceRoots: wanted };
    }
  }

  private async answerMesh(name: string): Promise<void> {
    const answer = await this.mesh(name);
    void this.panel?.webview.postMessage(answer);
  }

  private async mesh(name: string): Promise<ToPage> {
    const known = this.meshes.get(name);
    if (known !== undefined) {
      return { type: "mesh", name, base64: known };
    }
    const pending = this.request("matc.viewMesh", [name]);
    if (!pending) {
      return { type: "mesh", name, error: NOT_RUNNING };
    }
    try {
      const base64 = await pending;
      if (typeof base64 !== "string") {
        return { type: "mesh", name, error: `matc: the server has no mesh '${name}'.` };
      }
      this.meshes.set(name, base64);
      return { type: "mesh", name, base64 };
    } catch (error) {
      const detail = error instanceof Error ? error.message : String(error);
      return { type: "mesh", name, error: `matc: matc.viewMesh failed: ${detail}` };
    }
  }

  /** "Save…" in the page's shader panel: where to write it, beside the .mat file at first. */
  private async saveShader(name: string, text: string): Promise<void> {
    const base = path.basename(name) || "shader.glsl"; // the page is not trusted with paths
    const source = this.source;
    const folder =
      source?.scheme === "file" ? vscode.Uri.file(path.dirname(source.fsPath)) : vscode.workspace.workspaceFolders?.[0]?.uri;
    const target = await vscode.window.showSaveDialog({
      defaultUri: folder ? vscode.Uri.joinPath(folder, base) : undefined,
      filters: { "GLSL shader": ["frag", "vert", "glsl"], "All files": ["*"] },
      saveLabel: "Save Shader",
      title: `Save ${base}`,
    });
    if (!target) {
      return;
    }
    try {
      await vscode.workspace.fs.writeFile(target, new TextEncoder().encode(text));
      vscode.window.setStatusBarMessage(`matc: wrote ${path.posix.basename(target.path)}`, 4000);
    } catch (error) {
      const detail = error instanceof Error ? error.message : String(error);
      void vscode.window.showErrorMessage(`matc: could not write ${target.fsPath}: ${detail}`);
    }
  }

  private static title(source: vscode.Uri): string {
    return `3D: ${path.posix.basename(source.path)}`;
  }

  dispose(): void {
    clearTimeout(this.timer);
    this.panel?.dispose();
    this.disposables.forEach((d) => d.dispose());
  }
}
