// "matc: Open 3D Preview": one webview panel beside the editor running the
// viewer of `matc view` on the shader the server compiles from the document's
// text as edited (matc.viewDocument), redrawn ~150 ms after each edit and
// following the active .mat editor (documentPanel.ts). Meshes come from
// matc.viewMesh; the page's scene picker asks for documents built in a written
// scene (matc.viewDocument's {"scene": NAME}), and a scene's environment data
// comes from matc.viewEnvironment; the page's "Save…" asks where to write the
// shader; a line link reveals the line.
import * as path from "path";
import * as vscode from "vscode";
import { DocumentPanel, NOT_RUNNING, allowRoots, folderOf, newNonce, revealLine, workspaceFolders } from "./documentPanel";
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

/** A written scene's own mesh file, as the page names it (viewer.js's SCENE_MESH). */
const SCENE_MESH = "scene:";

/** How long typing must pause before the preview asks the server again. */
export const EDIT_DELAY_MS = 150;

export class PreviewPanel extends DocumentPanel<ViewDocument, ToPage> {
  static readonly viewType = "matc.preview";
  private timer: ReturnType<typeof setTimeout> | undefined;
  private readonly meshes = new Map<string, string>(); // name -> base64, for reloaded pages
  private readonly textureWatcher = vscode.workspace.createFileSystemWatcher(
    "**/*.{png,jpg,jpeg,bmp,gif,tga,tif,tiff,webp}",
  );
  private textureFiles = new Set<string>(); // fsPaths the shown document reads
  private scene: string | null = null; // the written scene the page picked (null: the default)

  constructor(
    private readonly request: ServerRequest,
    private readonly extensionUri: vscode.Uri,
  ) {
    super(PreviewPanel.viewType);
    this.listen(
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
    );
  }

  private textureChanged(uri: vscode.Uri): void {
    if (this.panel && this.textureFiles.has(uri.fsPath)) this.later();
  }

  private get viewer(): vscode.Uri {
    return vscode.Uri.joinPath(this.extensionUri, "dist", "viewer");
  }

  protected title(source: vscode.Uri): string {
    return `3D: ${path.posix.basename(source.path)}`;
  }

  protected webviewOptions(source: vscode.Uri): vscode.WebviewPanelOptions & vscode.WebviewOptions {
    // The viewer's script and style, and the textures: nothing else loads.
    return { enableScripts: true, enableForms: false, localResourceRoots: this.roots(source, []) };
  }

  protected html(webview: vscode.Webview): string {
    return previewHtml({
      nonce: newNonce(),
      cspSource: webview.cspSource,
      scriptUri: webview.asWebviewUri(vscode.Uri.joinPath(this.viewer, "viewer.js")).toString(),
      styleUri: webview.asWebviewUri(vscode.Uri.joinPath(this.viewer, "viewer.css")).toString(),
    });
  }

  protected closed(): void {
    clearTimeout(this.timer);
  }

  private later(): void {
    clearTimeout(this.timer);
    this.timer = setTimeout(() => {
      this.timer = undefined;
      void this.refresh();
    }, EDIT_DELAY_MS);
  }

  /** The document of the text as edited; one that does not compile goes too:
   * the page shows its diagnostics over the last good shader. */
  protected async ask(source: vscode.Uri): Promise<ViewDocument> {
    const file = path.posix.basename(source.path);
    const options = this.scene === null ? [] : [{ scene: this.scene }];
    const pending = this.request("matc.viewDocument", [source.toString(), ...options]);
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

  protected present(panel: vscode.WebviewPanel, source: vscode.Uri, document: ViewDocument): ToPage {
    return { type: "document", document: this.forPage(panel, source, document) };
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
    const beside = folderOf(source);
    const all = [this.viewer, ...(beside ? [beside] : []), ...textureFolders, ...workspaceFolders()];
    return all.filter((uri, i) => all.findIndex((other) => other.toString() === uri.toString()) === i);
  }

  protected received(raw: unknown): void {
    const message = fromPage(raw);
    if (!message || !this.panel) {
      return;
    }
    if (message.type === "mesh") {
      void this.answerMesh(message.name);
    } else if (message.type === "environment") {
      void this.answerEnvironment(message.url);
    } else if (message.type === "node") {
      void this.answerNode(message.material, message.name);
    } else if (message.type === "scene") {
      this.scene = message.name;
      void this.refresh();
    } else if (message.type === "saveShader") {
      void this.saveShader(message.name, message.text);
    } else if (message.type === "reveal" && this.source) {
      void revealLine(this.source, message.line - 1);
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
    this.post(answer);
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
    allowRoots(panel, this.roots(source, folders));
  }

  /** A written scene's environment data (a program names its URL), from the text as edited. */
  private async answerEnvironment(url: string): Promise<void> {
    const source = this.source;
    if (!source || !this.panel) {
      return;
    }
    const pending = this.request("matc.viewEnvironment", [source.toString(), url]);
    let answer: ToPage;
    if (!pending) {
      answer = { type: "environment", url, error: NOT_RUNNING };
    } else {
      try {
        const base64 = await pending;
        answer = typeof base64 === "string"
          ? { type: "environment", url, base64 }
          : { type: "environment", url, error: `matc: the server has no environment '${url}'.` };
      } catch (error) {
        const detail = error instanceof Error ? error.message : String(error);
        answer = { type: "environment", url, error: `matc: matc.viewEnvironment failed: ${detail}` };
      }
    }
    this.post(answer);
  }

  private async answerMesh(name: string): Promise<void> {
    this.post(await this.mesh(name));
  }

  private async mesh(name: string): Promise<ToPage> {
    // "scene:S": the mesh file written scene S of the text as edited names,
    // asked of the server each time (an edit may name another file).
    const ofScene = name.startsWith(SCENE_MESH);
    const known = ofScene ? undefined : this.meshes.get(name);
    if (known !== undefined) {
      return { type: "mesh", name, base64: known };
    }
    const source = this.source;
    const args = ofScene && source ? [name, source.toString()] : [name];
    const pending = this.request("matc.viewMesh", args);
    if (!pending) {
      return { type: "mesh", name, error: NOT_RUNNING };
    }
    try {
      const base64 = await pending;
      if (typeof base64 !== "string") {
        return { type: "mesh", name, error: `matc: the server has no mesh '${name}'.` };
      }
      if (!ofScene) {
        this.meshes.set(name, base64);
      }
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
    const folder = (source && folderOf(source)) ?? vscode.workspace.workspaceFolders?.[0]?.uri;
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

  dispose(): void {
    clearTimeout(this.timer);
    super.dispose();
  }
}
