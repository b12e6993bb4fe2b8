// Loads dist/extension.js with a stubbed `vscode` module (no VS Code download)
// and checks that package.json contributes the commands, activate() registers
// them and the matc-glsl provider, reports a server that cannot start, and
// (when ../../.venv/bin/matc exists) gets generated GLSL and the node graph
// webview's diagram from the real language server. The webview page itself is
// tested in a browser (tests/test_vscode.py).
"use strict";
const assert = require("assert");
const fs = require("fs");
const Module = require("module");
const path = require("path");

const bundle = path.resolve(__dirname, "..", "dist", "extension.js");
assert.ok(fs.existsSync(bundle), `missing ${bundle}: run npm run build first`);

// A permissive stand-in for any API the stub does not model: callable,
// constructible, every property another stand-in, never thenable.
function deep(name) {
  const cache = new Map();
  const target = function () {};
  return new Proxy(target, {
    get(_t, key) {
      if (key === "then") return undefined;
      if (key === Symbol.toPrimitive) return () => `[stub ${name}]`;
      if (key === Symbol.iterator) return function* () {};
      if (key === "prototype") return target.prototype;
      if (typeof key === "symbol") return undefined;
      if (!cache.has(key)) cache.set(key, deep(`${name}.${key}`));
      return cache.get(key);
    },
    apply() {
      return deep(`${name}()`);
    },
    construct() {
      return deep(`new ${name}`);
    },
  });
}

function makeVscode(settings) {
  const calls = {
    commands: new Map(), providers: new Map(), errors: [], warnings: [], tasks: [],
    panels: [], shown: [], diagnostics: new Map(),
  };
  class Disposable {
    constructor(fn) { this._fn = fn; }
    static from(...items) { return new Disposable(() => items.forEach((i) => i && i.dispose && i.dispose())); }
    dispose() { if (this._fn) this._fn(); this._fn = undefined; }
  }
  class EventEmitter {
    constructor() {
      this.listeners = [];
      this.event = (listener) => {
        this.listeners.push(listener);
        return new Disposable(() => { this.listeners = this.listeners.filter((l) => l !== listener); });
      };
    }
    fire(value) { this.listeners.slice().forEach((l) => l(value)); }
    dispose() { this.listeners = []; }
  }
  const saved = new EventEmitter();
  const activeEditor = new EventEmitter();
  calls.fire = { saved: (d) => saved.fire(d), activeEditor: (e) => activeEditor.fire(e) };
  class Position {
    constructor(line, character) { this.line = line; this.character = character; }
  }
  class Range {
    constructor(a, b, c, d) {
      [this.start, this.end] = typeof a === "number" ? [new Position(a, b), new Position(c, d)] : [a, b];
    }
  }
  class Selection extends Range {
    constructor(a, b, c, d) { super(a, b, c, d); this.anchor = this.start; this.active = this.end; }
  }
  // A webview panel that records what the extension sets and posts, and lets
  // the test post as the page would.
  function createWebviewPanel(viewType, title, showOptions, options) {
    const received = new EventEmitter();
    const disposed = new EventEmitter();
    const panel = {
      viewType, title, showOptions, posted: [], revealed: 0,
      webview: {
        options, html: "", cspSource: "vscode-webview://stub",
        asWebviewUri: (uri) => Uri.from({ scheme: "vscode-webview-resource", path: uri.path }),
        postMessage: async (message) => { panel.posted.push(message); return true; },
        onDidReceiveMessage: received.event,
      },
      fromPage: (message) => received.fire(message),
      reveal() { panel.revealed += 1; },
      onDidDispose: disposed.event,
      dispose() { disposed.fire(); },
    };
    calls.panels.push(panel);
    return panel;
  }
  // A read-only document over a file on disk, as openTextDocument gives.
  function openTextDocument(uri) {
    const lines = fs.readFileSync(uri.fsPath, "utf8").split("\n");
    return Promise.resolve({
      uri, languageId: "mat", lineCount: lines.length,
      lineAt: (line) => ({ range: new Range(line, 0, line, lines[line].length), text: lines[line] }),
    });
  }
  class Uri {
    constructor(scheme, p, query) { this.scheme = scheme; this.path = p; this.query = query || ""; this.fragment = ""; this.authority = ""; }
    static from(c) { return new Uri(c.scheme, c.path || "", c.query); }
    static file(p) { return new Uri("file", p); }
    static parse(s) {
      const m = /^([a-z][\w+.-]*):(?:\/\/[^/]*)?([^?#]*)(?:\?([^#]*))?/i.exec(s);
      return new Uri(m[1], decodeURIComponent(m[2]), m[3]);
    }
    get fsPath() { return this.path; }
    with(change) { return new Uri(change.scheme ?? this.scheme, change.path ?? this.path, change.query ?? this.query); }
    toString() {
      const p = this.path.split("/").map(encodeURIComponent).join("/");
      return `${this.scheme}://${p}${this.query ? "?" + this.query : ""}`;
    }
    toJSON() { return this.toString(); }
  }
  const base = {
    Disposable,
    EventEmitter,
    Uri,
    Position,
    Range,
    Selection,
    ViewColumn: { Active: -1, Beside: -2, One: 1 },
    TextEditorRevealType: { Default: 0, InCenter: 1, InCenterIfOutsideViewport: 2, AtTop: 3 },
    DiagnosticSeverity: { Error: 0, Warning: 1, Information: 2, Hint: 3 },
    TaskRevealKind: { Always: 1, Silent: 2, Never: 3 },
    TaskScope: { Global: 1, Workspace: 2 },
    Task: class { constructor(...a) { this.args = a; } },
    ShellExecution: class { constructor(...a) { this.args = a; } },
    version: "1.85.0",
    env: { appName: "Visual Studio Code (stub)", language: "en", uiKind: 1, machineId: "stub", sessionId: "stub", appRoot: "/", uriScheme: "vscode" },
    UIKind: { Desktop: 1, Web: 2 },
    commands: {
      // As VS Code's extension host: a taken id throws (and a language client
      // registering the server's commands under our ids would fail to start).
      registerCommand(id, fn) {
        if (calls.commands.has(id)) throw new Error(`command '${id}' already exists`);
        calls.commands.set(id, fn);
        return new Disposable(() => calls.commands.delete(id));
      },
      executeCommand: async () => undefined,
      getCommands: async () => [...calls.commands.keys()],
    },
    window: {
      showErrorMessage(message) { calls.errors.push(String(message)); return Promise.resolve(undefined); },
      showWarningMessage(message) { calls.warnings.push(String(message)); return Promise.resolve(undefined); },
      showInformationMessage: () => Promise.resolve(undefined),
      createOutputChannel(name) {
        const ch = deep(`OutputChannel(${name})`);
        return new Proxy({ name, text: "", append(t) { this.text += t; }, appendLine(t) { this.text += t + "\n"; }, dispose() {} }, {
          get(t, k) { return k in t ? t[k] : ch[k]; },
        });
      },
      activeTextEditor: undefined,
      visibleTextEditors: [],
      createWebviewPanel,
      showTextDocument: async (document, options) => {
        calls.shown.push({ document, options });
        return { document, revealRange: (range, how) => calls.shown.at(-1).revealed = { range, how } };
      },
      onDidChangeActiveTextEditor: activeEditor.event,
      onDidChangeVisibleTextEditors: new EventEmitter().event,
    },
    workspace: {
      registerTextDocumentContentProvider(scheme, provider) { calls.providers.set(scheme, provider); return new Disposable(); },
      getConfiguration(section) {
        return {
          get(key, fallback) {
            const full = section ? `${section}.${key}` : key;
            return full in settings ? settings[full] : fallback;
          },
          has: (key) => `${section}.${key}` in settings,
          inspect: () => undefined,
          update: async () => undefined,
        };
      },
      textDocuments: [],
      workspaceFolders: undefined,
      onDidChangeTextDocument: new EventEmitter().event,
      onDidChangeConfiguration: new EventEmitter().event,
      onDidOpenTextDocument: new EventEmitter().event,
      onDidCloseTextDocument: new EventEmitter().event,
      onDidSaveTextDocument: saved.event,
      openTextDocument,
      onWillSaveTextDocument: new EventEmitter().event,
      onDidChangeWorkspaceFolders: new EventEmitter().event,
      getWorkspaceFolder: () => undefined,
      createFileSystemWatcher: () => deep("FileSystemWatcher"),
    },
    tasks: { executeTask: async (task) => { calls.tasks.push(task); } },
    languages: {
      setTextDocumentLanguage: async (d) => d,
      getDiagnostics: (uri) => calls.diagnostics.get(uri.toString()) ?? [],
    },
  };
  const root = deep("vscode");
  const wrap = (obj, name) =>
    new Proxy(obj, {
      get(t, k) {
        if (k in t) {
          const v = t[k];
          return v && typeof v === "object" && !Array.isArray(v) && v.constructor === Object ? wrap(v, `${name}.${String(k)}`) : v;
        }
        if (k === "then" || typeof k === "symbol") return undefined;
        return root[`${name}.${k}`];
      },
    });
  return { vscode: wrap(base, "vscode"), calls };
}

function loadExtension(vscode) {
  const original = Module._load;
  Module._load = function (request, parent, isMain) {
    if (request === "vscode") return vscode;
    return original.call(this, request, parent, isMain);
  };
  try {
    delete require.cache[bundle];
    return require(bundle);
  } finally {
    Module._load = original;
  }
}

function makeContext() {
  return {
    subscriptions: [],
    extensionPath: path.resolve(__dirname, ".."),
    extensionUri: { fsPath: path.resolve(__dirname, "..") },
    globalState: { get: () => undefined, update: async () => undefined },
    workspaceState: { get: () => undefined, update: async () => undefined },
    asAbsolutePath: (p) => path.resolve(__dirname, "..", p),
  };
}

const withTimeout = (promise, ms, what) =>
  Promise.race([promise, new Promise((_, reject) => setTimeout(() => reject(new Error(`timeout: ${what}`)), ms))]);

// "matc: Show Node Graph" in the palette and the editor title of .mat files.
function testContributions() {
  const manifest = JSON.parse(fs.readFileSync(path.resolve(__dirname, "..", "package.json"), "utf8"));
  const { commands, menus } = manifest.contributes;
  for (const id of ["matc.showGlsl", "matc.showGraph", "matc.build"]) {
    const command = commands.find((c) => c.command === id);
    assert.ok(command && command.category === "matc" && command.title, `${id} contributed with a title`);
    assert.ok(
      menus.commandPalette.some((m) => m.command === id && m.when === "editorLangId == mat"),
      `${id} in the palette for the mat language`,
    );
    assert.ok(
      menus["editor/title"].some((m) => m.command === id && m.when === "resourceLangId == mat"),
      `${id} in the editor title of .mat files`,
    );
  }
  assert.strictEqual(commands.find((c) => c.command === "matc.showGraph").title, "Show Node Graph");
  console.log("ok - package.json contributes matc.showGlsl, matc.showGraph, matc.build to the palette and editor title");
}

async function testMissingServer() {
  const { vscode, calls } = makeVscode({ "matc.server.path": "/nonexistent/matc-lsp", "matc.server.args": ["lsp", "--stdio"] });
  const extension = loadExtension(vscode);
  assert.strictEqual(typeof extension.activate, "function", "activate is exported");
  assert.strictEqual(typeof extension.deactivate, "function", "deactivate is exported");
  const context = makeContext();
  await withTimeout(extension.activate(context), 10000, "activate");
  assert.ok(calls.commands.has("matc.showGlsl"), "matc.showGlsl registered");
  assert.ok(calls.commands.has("matc.build"), "matc.build registered");
  assert.ok(calls.commands.has("matc.showGraph"), "matc.showGraph registered");
  assert.ok(calls.providers.has("matc-glsl"), "matc-glsl content provider registered");
  assert.ok(context.subscriptions.length >= 4, "disposables pushed to context.subscriptions");
  const ours = calls.errors.filter((m) => m.includes("matc.server.path"));
  assert.ok(ours.length >= 1, `a clear start-failure message, got ${JSON.stringify(calls.errors)}`);
  assert.ok(ours[0].includes("/nonexistent/matc-lsp"), "the message names the command");
  // The virtual document explains instead of throwing when there is no server.
  const provider = calls.providers.get("matc-glsl");
  const text = await provider.provideTextDocumentContent(
    vscode.Uri.from({ scheme: "matc-glsl", path: "/x.frag", query: encodeURIComponent("file:///x.mat") }),
  );
  assert.match(text, /not running/);
  // Build: a task running `matc build FILE -o DIR` with the $matc problem matcher.
  await calls.commands.get("matc.build")(vscode.Uri.file("/tmp/demo/a.mat"));
  assert.strictEqual(calls.tasks.length, 1, "matc.build runs one task");
  const [, , , , execution, matchers] = calls.tasks[0].args;
  assert.deepStrictEqual(execution.args[1], ["build", "/tmp/demo/a.mat", "-o", "/tmp/demo/build"]);
  assert.deepStrictEqual(matchers, ["$matc"]);
  // The graph panel: beside the editor, scripts on, a nonce'd CSP, and a clear
  // message instead of a diagram when there is no server.
  await calls.commands.get("matc.showGraph")(vscode.Uri.file("/tmp/demo/a.mat"));
  assert.strictEqual(calls.panels.length, 1, "one webview panel");
  const [panel] = calls.panels;
  assert.strictEqual(panel.viewType, "matc.graph");
  assert.strictEqual(panel.title, "Graph: a.mat");
  assert.strictEqual(panel.showOptions.viewColumn, vscode.ViewColumn.Beside);
  assert.strictEqual(panel.webview.options.enableScripts, true);
  assert.strictEqual(panel.webview.options.localResourceRoots[0].path, "/tmp/demo");
  const nonce = /script-src 'nonce-([^']+)'/.exec(panel.webview.html);
  assert.ok(nonce && panel.webview.html.includes(`<script nonce="${nonce[1]}">`), "a nonce'd script");
  assert.match(panel.webview.html, /img-src vscode-webview:\/\/stub;/);
  assert.match(panel.posted.at(-1).message, /language server is not running/);
  panel.fromPage({ type: "ready" });
  assert.strictEqual(panel.posted.length, 2, "the page's ready is answered with the latest state");
  await calls.commands.get("matc.showGraph")(vscode.Uri.file("/tmp/demo/a.mat"));
  assert.strictEqual(calls.panels.length, 1, "the command reveals the open panel, not a second one");
  assert.strictEqual(panel.revealed, 1);
  await extension.deactivate();
  context.subscriptions.forEach((d) => d && d.dispose && d.dispose());
  console.log("ok - bundle loads, activate registers matc.showGlsl, matc.build, matc-glsl; a missing server is reported");
}

async function testRealServer() {
  // MATC_LSP_PATH (set by tests/test_vscode.py) or the repository's .venv.
  const matc = process.env.MATC_LSP_PATH || path.resolve(__dirname, "..", "..", "..", ".venv", "bin", "matc");
  const example = path.resolve(__dirname, "..", "..", "..", "examples", "masks.mat");
  if (!fs.existsSync(matc) || !fs.existsSync(example)) {
    console.log("ok - # SKIP real server: no matc at " + matc);
    return;
  }
  const { vscode, calls } = makeVscode({ "matc.server.path": matc, "matc.server.args": ["lsp", "--stdio"] });
  const extension = loadExtension(vscode);
  const context = makeContext();
  await withTimeout(extension.activate(context), 20000, "activate with the real server");
  assert.deepStrictEqual(calls.errors, [], "the real server starts without an error");
  const provider = calls.providers.get("matc-glsl");
  const source = vscode.Uri.file(example).toString();
  const glsl = await withTimeout(
    provider.provideTextDocumentContent(
      vscode.Uri.from({ scheme: "matc-glsl", path: "/masks.frag", query: encodeURIComponent(source) }),
    ),
    20000,
    "matc.showGlsl",
  );
  assert.match(glsl, /#version 400/, `GLSL from the server, got: ${glsl.slice(0, 200)}`);
  await testGraphPanel(vscode, calls, example);
  await withTimeout(extension.deactivate(), 10000, "deactivate");
  console.log("ok - the real matc server starts and matc.showGlsl returns the fragment shader");
  console.log("ok - matc.showGraph shows the server's diagram, reveals a clicked node's line, redraws on save");
}

/** The graph panel against the real server: the diagram with node locations,
 * a page's click revealing the line, a save redrawing, a broken file keeping
 * the page's diagram with a message, and following the active .mat editor. */
async function testGraphPanel(vscode, calls, example) {
  const source = vscode.Uri.file(example);
  await withTimeout(calls.commands.get("matc.showGraph")(source), 20000, "matc.showGraph");
  const [panel] = calls.panels;
  const graph = panel.posted.at(-1);
  assert.strictEqual(graph.type, "graph", `a diagram, got ${JSON.stringify(graph).slice(0, 300)}`);
  assert.match(graph.svg, /<svg/);
  assert.strictEqual(graph.source, source.toString());
  assert.strictEqual(graph.imageBase, "vscode-webview-resource:///" + path.dirname(example).slice(1) + "/");
  const lines = fs.readFileSync(example, "utf8").split("\n");
  const red = lines.findIndex((l) => l.trim().startsWith("red ="));
  assert.deepStrictEqual(
    graph.nodes.find((n) => n.id === "RedWood.red"),
    { id: "RedWood.red", line: red, character: lines[red].indexOf("multiply") },
  );
  // The page posts a click; the editor selects that line.
  panel.fromPage({ type: "reveal", source: graph.source, id: "RedWood.red", line: red, character: 10 });
  await new Promise((resolve) => setTimeout(resolve, 50));
  const shown = calls.shown.at(-1);
  assert.ok(shown, "showTextDocument called");
  assert.strictEqual(shown.document.uri.fsPath, example);
  const { start, end } = shown.options.selection;
  assert.deepStrictEqual([start.line, start.character, end.line, end.character], [red, 0, red, lines[red].length]);
  assert.strictEqual(shown.revealed.how, vscode.TextEditorRevealType.InCenterIfOutsideViewport);
  // A save of the shown document asks again; another file's save does not.
  const before = panel.posted.length;
  calls.fire.saved({ uri: vscode.Uri.file("/elsewhere/b.mat") });
  await new Promise((resolve) => setTimeout(resolve, 300));
  assert.strictEqual(panel.posted.length, before, "another file's save redraws nothing");
  calls.fire.saved({ uri: source });
  await waitFor(() => panel.posted.length > before, "a redraw after the save");
  assert.strictEqual(panel.posted.at(-1).type, "graph");
  // Focus coming back to the shown document (as after a reveal) asks nothing.
  const settled = panel.posted.length;
  calls.fire.activeEditor({ document: { uri: source, languageId: "mat" } });
  await new Promise((resolve) => setTimeout(resolve, 300));
  assert.strictEqual(panel.posted.length, settled, "no redraw when the shown document is focused");
  // The active editor moves to a file with no diagram: the message names it.
  const broken = path.join(fs.mkdtempSync(path.join(require("os").tmpdir(), "matc-")), "broken.mat");
  fs.writeFileSync(broken, "material A {\n  output { color = \n}\n");
  const brokenUri = vscode.Uri.file(broken);
  calls.diagnostics.set(brokenUri.toString(), [{ severity: vscode.DiagnosticSeverity.Error }]);
  calls.fire.activeEditor({ document: { uri: brokenUri, languageId: "mat" } });
  await waitFor(() => panel.posted.length > settled, "a message for the broken file");
  const error = panel.posted.at(-1);
  assert.strictEqual(error.type, "error");
  assert.match(error.message, /broken\.mat does not compile \(1 error; see the Problems panel\)/);
  assert.strictEqual(panel.title, "Graph: broken.mat");
  calls.fire.activeEditor({ document: { uri: vscode.Uri.file("/x.glsl"), languageId: "glsl" } });
  assert.strictEqual(panel.title, "Graph: broken.mat", "a non-.mat editor is not followed");
}

async function waitFor(condition, what, ms = 20000) {
  const deadline = Date.now() + ms;
  while (!condition()) {
    if (Date.now() > deadline) throw new Error(`timeout: ${what}`);
    await new Promise((resolve) => setTimeout(resolve, 20));
  }
}

(async () => {
  testContributions();
  await testMissingServer();
  await testRealServer();
})().then(
  () => process.exit(0),
  (error) => {
    console.error("not ok -", error && error.stack ? error.stack : error);
    process.exit(1);
  },
);
