// The matc VS Code extension: a LanguageClient for `matc lsp --stdio`, the
// "Show Generated GLSL" virtual document, the "Show Node Graph" webview
// (graphPanel.ts), the "Open 3D Preview" webview (previewPanel.ts) and the
// "Build Material" task.
import * as path from "path";
import * as vscode from "vscode";
import {
  DynamicFeature,
  ExecuteCommandRequest,
  LanguageClient,
  LanguageClientOptions,
  ServerOptions,
  StaticFeature,
} from "vscode-languageclient/node";
import { GraphPanel } from "./graphPanel";
import { PreviewPanel } from "./previewPanel";

export const GLSL_SCHEME = "matc-glsl";

let client: LanguageClient | undefined;

interface ServerCommand {
  command: string;
  args: string[];
}

export function serverCommand(): ServerCommand {
  const config = vscode.workspace.getConfiguration("matc");
  const command = config.get<string>("server.path") || "matc";
  const args = config.get<string[]>("server.args") ?? ["lsp", "--stdio"];
  return { command, args: Array.isArray(args) ? args : ["lsp", "--stdio"] };
}

function startFailureMessage(server: ServerCommand, error: unknown): string {
  const detail = error instanceof Error ? error.message : String(error);
  return (
    `matc: could not start the language server with ` +
    `"${[server.command, ...server.args].join(" ")}" (${detail}). ` +
    `Install matc (pip install -e . in the matc repository) or set ` +
    `"matc.server.path" to the matc executable, e.g. /path/to/matc/.venv/bin/matc.`
  );
}

/** A client that leaves the server's commands (matc.showGlsl, matc.showGraph, ...) to
 * us: its built-in feature would register them as VS Code commands under the ids
 * this extension registers first, and VS Code throws on a taken id, failing the
 * start. We send workspace/executeCommand ourselves. */
class MatcClient extends LanguageClient {
  override registerFeature(feature: StaticFeature | DynamicFeature<unknown>): void {
    if ("registrationType" in feature && feature.registrationType.method === ExecuteCommandRequest.method) {
      return;
    }
    super.registerFeature(feature);
  }
}

async function startClient(context: vscode.ExtensionContext): Promise<void> {
  const server = serverCommand();
  // No `transport`: an Executable without one talks over stdio and the client
  // appends nothing (TransportKind.stdio would add a second --stdio to args).
  const serverOptions: ServerOptions = {
    command: server.command,
    args: server.args,
  };
  const clientOptions: LanguageClientOptions = {
    documentSelector: [
      { scheme: "file", language: "mat" },
      { scheme: "untitled", language: "mat" },
    ],
    synchronize: {
      configurationSection: "matc",
    },
    outputChannelName: "matc language server",
  };
  const created = new MatcClient("matc", "matc language server", serverOptions, clientOptions);
  client = created;
  try {
    await created.start();
  } catch (error) {
    client = undefined;
    void vscode.window.showErrorMessage(startFailureMessage(server, error), "Open Settings").then(
      (choice) => {
        if (choice === "Open Settings") {
          void vscode.commands.executeCommand("workbench.action.openSettings", "matc.server");
        }
      },
    );
  }
}

/** The read-only `matc-glsl:` documents: the fragment shader the server generates. */
export class GlslProvider implements vscode.TextDocumentContentProvider {
  private readonly changed = new vscode.EventEmitter<vscode.Uri>();
  readonly onDidChange = this.changed.event;

  static glslUri(source: vscode.Uri): vscode.Uri {
    const base = path.posix.basename(source.path).replace(/\.mat$/, "");
    return vscode.Uri.from({
      scheme: GLSL_SCHEME,
      path: `/${base}.frag`,
      query: encodeURIComponent(source.toString()),
    });
  }

  static sourceUri(glsl: vscode.Uri): string {
    return decodeURIComponent(glsl.query);
  }

  private readonly pending = new Map<string, ReturnType<typeof setTimeout>>();

  /** Re-ask for the shader of `source` ~300 ms after its last edit. */
  refresh(source: vscode.Uri): void {
    const key = source.toString();
    const previous = this.pending.get(key);
    if (previous !== undefined) {
      clearTimeout(previous);
    }
    this.pending.set(
      key,
      setTimeout(() => {
        this.pending.delete(key);
        this.changed.fire(GlslProvider.glslUri(source));
      }, 300),
    );
  }

  async provideTextDocumentContent(uri: vscode.Uri): Promise<string> {
    const source = GlslProvider.sourceUri(uri);
    if (!client) {
      return "// matc: the language server is not running (see the matc output channel).\n";
    }
    try {
      const result = await client.sendRequest<string | null>("workspace/executeCommand", {
        command: "matc.showGlsl",
        arguments: [source],
      });
      if (typeof result === "string") {
        return result;
      }
      return "// matc: the material does not compile; see the Problems panel.\n";
    } catch (error) {
      const detail = error instanceof Error ? error.message : String(error);
      return `// matc: matc.showGlsl failed: ${detail}\n`;
    }
  }

  dispose(): void {
    for (const timer of this.pending.values()) {
      clearTimeout(timer);
    }
    this.pending.clear();
    this.changed.dispose();
  }
}

function activeMatDocument(): vscode.TextDocument | undefined {
  const document = vscode.window.activeTextEditor?.document;
  if (!document || document.languageId !== "mat") {
    void vscode.window.showWarningMessage("matc: open a .mat file first.");
    return undefined;
  }
  return document;
}

async function showGlsl(provider: GlslProvider, resource?: vscode.Uri): Promise<void> {
  const uri = resource ?? activeMatDocument()?.uri;
  if (!uri) {
    return;
  }
  const document = await vscode.workspace.openTextDocument(GlslProvider.glslUri(uri));
  await vscode.languages.setTextDocumentLanguage(document, "glsl").then(
    (d) => vscode.window.showTextDocument(d, { viewColumn: vscode.ViewColumn.Beside, preview: false, preserveFocus: true }),
    () => vscode.window.showTextDocument(document, { viewColumn: vscode.ViewColumn.Beside, preview: false, preserveFocus: true }),
  );
}

/** `matc build FILE -o DIR` through the same launcher as the server: the
 * configured args up to "lsp" (e.g. ["-m", "matc"] for a Python interpreter). */
export function buildArgs(serverArgs: string[], file: string, outDir: string): string[] {
  const lsp = serverArgs.indexOf("lsp");
  const prefix = lsp >= 0 ? serverArgs.slice(0, lsp) : [];
  return [...prefix, "build", file, "-o", outDir];
}

async function buildMaterial(resource?: vscode.Uri): Promise<void> {
  const uri = resource ?? activeMatDocument()?.uri;
  if (!uri || uri.scheme !== "file") {
    if (uri) {
      void vscode.window.showWarningMessage("matc: save the file before building it.");
    }
    return;
  }
  const open = vscode.workspace.textDocuments.find((d) => d.uri.toString() === uri.toString());
  if (open?.isDirty) {
    await open.save();
  }
  const server = serverCommand();
  const file = uri.fsPath;
  const outDir = path.join(path.dirname(file), "build");
  const folder = vscode.workspace.getWorkspaceFolder(uri);
  const task = new vscode.Task(
    { type: "shell", task: "matc build" },
    folder ?? vscode.TaskScope.Workspace,
    `build ${path.basename(file)}`,
    "matc",
    new vscode.ShellExecution(server.command, buildArgs(server.args, file, outDir), {
      cwd: path.dirname(file),
    }),
    // No problem matcher: the language server already reports these diagnostics
    // for the text as edited; the task's copy would sit beside them and stay,
    // stale, after the fix until the next build. The errors show in the terminal.
    [],
  );
  task.presentationOptions = { reveal: vscode.TaskRevealKind.Always, clear: true };
  await vscode.tasks.executeTask(task);
}

async function showGraph(graphs: GraphPanel, resource?: vscode.Uri): Promise<void> {
  const uri = resource ?? activeMatDocument()?.uri;
  if (uri) {
    await graphs.show(uri);
  }
}

async function openPreview(previews: PreviewPanel, resource?: vscode.Uri): Promise<void> {
  const uri = resource ?? activeMatDocument()?.uri;
  if (uri) {
    await previews.show(uri);
  }
}

export async function activate(context: vscode.ExtensionContext): Promise<void> {
  const provider = new GlslProvider();
  const graphs = new GraphPanel((source) =>
    client?.sendRequest<unknown>("workspace/executeCommand", {
      command: "matc.showGraph",
      arguments: [source, { nodes: true }],
    }),
  );
  const previews = new PreviewPanel(
    (command, args) => client?.sendRequest<unknown>("workspace/executeCommand", { command, arguments: args }),
    context.extensionUri,
  );
  context.subscriptions.push(
    provider,
    graphs,
    previews,
    vscode.workspace.registerTextDocumentContentProvider(GLSL_SCHEME, provider),
    vscode.commands.registerCommand("matc.showGlsl", (resource?: vscode.Uri) => showGlsl(provider, resource)),
    vscode.commands.registerCommand("matc.showGraph", (resource?: vscode.Uri) => showGraph(graphs, resource)),
    vscode.commands.registerCommand("matc.openPreview", (resource?: vscode.Uri) => openPreview(previews, resource)),
    vscode.commands.registerCommand("matc.build", (resource?: vscode.Uri) => buildMaterial(resource)),
    vscode.workspace.onDidChangeTextDocument((event) => {
      if (event.document.languageId === "mat") {
        provider.refresh(event.document.uri);
      }
    }),
    vscode.workspace.onDidChangeConfiguration(async (event) => {
      if (event.affectsConfiguration("matc.server")) {
        await client?.stop().catch(() => undefined);
        await startClient(context);
      }
    }),
  );
  await startClient(context);
}

export async function deactivate(): Promise<void> {
  if (client) {
    await client.stop();
    client = undefined;
  }
}
