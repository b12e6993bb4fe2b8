// Loads dist/extension.js with a stubbed `vscode` module (no VS Code download)
// and checks that package.json contributes the commands, activate() registers
// them and the matc-glsl provider, reports a server that cannot start, and
// (when ../../.venv/bin/matc exists) gets generated GLSL, the node graph
// webview's diagram and the 3D preview's documents and meshes from the real
// language server. The webview pages themselves are tested in a browser
// (tests/test_vscode.py).
"use strict";
const assert = require("assert");
const fs = require("fs");
const Module = require("module");
const path = require("path");

const bundle = path.resolve(__dirname, "..", "dist", "extension.js");
assert.ok(fs.existsSync(bundle), `missing ${bundle}: run npm run build first`);

// What VS Code 1.100 gives as webview.cspSource (webviewGenericCspSource in
// src/vs/workbench/contrib/webview/common/webview.ts): two sources, one quoted.
const CSP_SOURCE = "'self' https://*.vscode-cdn.net";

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
    panels: [], shown: [], diagnostics: new Map(), saveDialogs: [], written: [], saveTarget: undefined,
    watchers: [],
  };
  class Disposable {
    constructor(fn) { this._fn = fn; }
    static from(...items) { return new Disposable(() => items.forEach((i) => i && i.dispose && i.dispose())); }
    dispose() { if (this._fn) this._fn(); this._fn = undefined; }
  }
  class EventEmitter {
    constructor() {
      this.listeners = [];
      // As VS Code's: `thisArgs` is what the listener is called on (the client needs it).
      this.event = (listener, thisArgs) => {
        const bound = thisArgs === undefined ? listener : listener.bind(thisArgs);
        this.listeners.push(bound);
        return new Disposable(() => { this.listeners = this.listeners.filter((l) => l !== bound); });
      };
    }
    fire(value) { this.listeners.slice().forEach((l) => l(value)); }
    dispose() { this.listeners = []; }
  }
  const saved = new EventEmitter();
  const activeEditor = new EventEmitter();
  const opened = new EventEmitter();
  const changed = new EventEmitter();
  calls.fire = {
    saved: (d) => saved.fire(d), activeEditor: (e) => activeEditor.fire(e),
    opened: (d) => opened.fire(d), changed: (e) => changed.fire(e),
  };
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
        options, html: "", cspSource: CSP_SOURCE,
        asWebviewUri: (uri) => Uri.from({ scheme: "vscode-webview-resource", path: uri.path, query: uri.query }),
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
    static joinPath(base, ...parts) { return new Uri(base.scheme, path.posix.join(base.path, ...parts), base.query); }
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
      showSaveDialog: async (options) => { calls.saveDialogs.push(options); return calls.saveTarget; },
      setStatusBarMessage: () => new Disposable(),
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
      onDidChangeTextDocument: changed.event,
      onDidChangeConfiguration: new EventEmitter().event,
      onDidOpenTextDocument: opened.event,
      onDidCloseTextDocument: new EventEmitter().event,
      onDidSaveTextDocument: saved.event,
      openTextDocument,
      onWillSaveTextDocument: new EventEmitter().event,
      onDidChangeWorkspaceFolders: new EventEmitter().event,
      getWorkspaceFolder: () => undefined,
      createFileSystemWatcher(pattern) {
        const changed = new EventEmitter();
        const created = new EventEmitter();
        calls.watchers.push({ pattern, changed, created });
        return { onDidChange: changed.event, onDidCreate: created.event, onDidDelete: new EventEmitter().event, dispose() {} };
      },
      fs: {
        writeFile: async (uri, bytes) => { calls.written.push(uri); fs.writeFileSync(uri.fsPath, bytes); },
      },
    },
    tasks: { executeTask: async (task) => { calls.tasks.push(task); } },
    languages: {
      setTextDocumentLanguage: async (d) => d,
      getDiagnostics: (uri) => calls.diagnostics.get(uri.toString()) ?? [],
      // The client syncs what the selector matches: our documents are all .mat.
      match: (_selector, document) => (document.languageId === "mat" ? 10 : 0),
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

function makeContext(vscode) {
  return {
    subscriptions: [],
    extensionPath: path.resolve(__dirname, ".."),
    extensionUri: vscode.Uri.file(path.resolve(__dirname, "..")),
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
  for (const id of ["matc.showGlsl", "matc.showGraph", "matc.openPreview", "matc.build"]) {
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
  assert.strictEqual(commands.find((c) => c.command === "matc.openPreview").title, "Open 3D Preview");
  assert.strictEqual(manifest.activationEvents.includes("onLanguage:mat"), true);
  console.log("ok - package.json contributes matc.showGlsl, matc.showGraph, matc.openPreview, matc.build to the palette and editor title");
}

async function testMissingServer() {
  const { vscode, calls } = makeVscode({ "matc.server.path": "/nonexistent/matc-lsp", "matc.server.args": ["lsp", "--stdio"] });
  const extension = loadExtension(vscode);
  assert.strictEqual(typeof extension.activate, "function", "activate is exported");
  assert.strictEqual(typeof extension.deactivate, "function", "deactivate is exported");
  const context = makeContext(vscode);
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
  // Build: a task running `matc build FILE -o DIR`, without a problem matcher
  // (the server's diagnostics are the live copy of what it would match).
  await calls.commands.get("matc.build")(vscode.Uri.file("/tmp/demo/a.mat"));
  assert.strictEqual(calls.tasks.length, 1, "matc.build runs one task");
  const [, , , , execution, matchers] = calls.tasks[0].args;
  assert.deepStrictEqual(execution.args[1], ["build", "/tmp/demo/a.mat", "-o", "/tmp/demo/build"]);
  assert.deepStrictEqual(matchers, [], "no second, stale copy of the server's diagnostics");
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
  assert.ok(panel.webview.html.includes(`img-src ${CSP_SOURCE};`), "images from the webview's sources");
  assert.match(panel.posted.at(-1).message, /language server is not running/);
  panel.fromPage({ type: "ready" });
  assert.strictEqual(panel.posted.length, 2, "the page's ready is answered with the latest state");
  await calls.commands.get("matc.showGraph")(vscode.Uri.file("/tmp/demo/a.mat"));
  assert.strictEqual(calls.panels.length, 1, "the command reveals the open panel, not a second one");
  assert.strictEqual(panel.revealed, 1);
  // Closed, the panel forgets its page: a late "ready" from it is not answered,
  // and the command opens a new panel.
  panel.dispose();
  const closed = panel.posted.length;
  panel.fromPage({ type: "ready" });
  assert.strictEqual(panel.posted.length, closed, "a closed panel posts nothing");
  await calls.commands.get("matc.showGraph")(vscode.Uri.file("/tmp/demo/a.mat"));
  assert.strictEqual(calls.panels.length, 2, "the command opens a new panel once the old one is closed");
  assert.strictEqual(calls.panels[1].posted.length, 1);
  await testPreviewWithoutServer(vscode, calls);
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
  const context = makeContext(vscode);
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
  await testPreviewPanel(vscode, calls, example);
  await withTimeout(extension.deactivate(), 10000, "deactivate");
  console.log("ok - the real matc server starts and matc.showGlsl returns the fragment shader");
  console.log("ok - matc.showGraph shows the server's diagram, reveals a clicked node's line, redraws on save");
  console.log("ok - matc.openPreview posts the server's document on each edit (debounced) and texture change, follows the editor, answers meshes and node programs, saves shaders");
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
  // Two saves in a row: the second request overtakes the first, whose answer is dropped.
  const twice = panel.posted.length;
  calls.fire.saved({ uri: source });
  calls.fire.saved({ uri: source });
  await waitFor(() => panel.posted.length > twice, "a redraw after two saves");
  await new Promise((resolve) => setTimeout(resolve, 300));
  assert.strictEqual(panel.posted.length, twice + 1, "one redraw: the overtaken answer is dropped");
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

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** The 3D preview's page: beside the editor, the viewer from dist/viewer/ under
 * a nonce'd CSP without eval, the boot JSON of the "vscode" transport. */
function checkPreviewPage(vscode, panel, folder) {
  assert.strictEqual(panel.viewType, "matc.preview");
  assert.strictEqual(panel.showOptions.viewColumn, vscode.ViewColumn.Beside);
  assert.strictEqual(panel.showOptions.preserveFocus, true);
  assert.strictEqual(panel.webview.options.enableScripts, true);
  assert.strictEqual(panel.webview.options.enableForms, false);
  const viewer = path.resolve(__dirname, "..", "dist", "viewer");
  const roots = panel.webview.options.localResourceRoots.map((r) => r.path);
  assert.deepStrictEqual(roots.slice(0, 2), [viewer, folder], "the viewer's folder and the .mat file's");
  const html = panel.webview.html;
  const csp = /<meta http-equiv="Content-Security-Policy" content="([^"]+)">/.exec(html)[1];
  const nonce = /script-src 'nonce-([A-Za-z0-9+/=]{16,})'$/.exec(csp);
  assert.ok(nonce, `script-src is the nonce alone, got ${csp}`);
  assert.deepStrictEqual(csp.split("; "), [
    "default-src 'none'",
    `img-src ${CSP_SOURCE} data: blob:`,
    `style-src ${CSP_SOURCE} 'nonce-${nonce[1]}'`,
    `script-src 'nonce-${nonce[1]}'`,
  ]);
  assert.ok(!/unsafe/.test(csp), "no 'unsafe-eval' or 'unsafe-inline'");
  assert.ok(html.includes('<div id="matc-viewer"></div>'));
  const boot = /<script id="matc-boot" type="application\/json">([^<]*)<\/script>/.exec(html);
  assert.deepStrictEqual(JSON.parse(boot[1]), { transport: "vscode", material: null });
  const resource = (name) => `vscode-webview-resource://${path.join(viewer, name)}`;
  assert.ok(html.includes(`<script nonce="${nonce[1]}" src="${resource("viewer.js")}"></script>`), "viewer.js, nonce'd");
  assert.ok(html.includes(`<link rel="stylesheet" nonce="${nonce[1]}" href="${resource("viewer.css")}">`), "viewer.css");
  assert.ok(fs.existsSync(path.join(viewer, "viewer.js")) && fs.existsSync(path.join(viewer, "viewer.css")), "copied by the build");
}

/** Without a server the preview still opens, and its overlay says why it is empty. */
async function testPreviewWithoutServer(vscode, calls) {
  assert.ok(calls.commands.has("matc.openPreview"), "matc.openPreview registered");
  await calls.commands.get("matc.openPreview")(vscode.Uri.file("/tmp/demo/a.mat"));
  const panel = calls.panels.at(-1);
  checkPreviewPage(vscode, panel, "/tmp/demo");
  assert.strictEqual(panel.title, "3D: a.mat");
  const message = panel.posted.at(-1);
  assert.strictEqual(message.type, "document");
  assert.strictEqual(message.document.format, "matc-view");
  assert.strictEqual(message.document.ok, false);
  assert.match(message.document.diagnostics[0].text, /language server is not running/);
  panel.fromPage({ type: "mesh", name: "cube" });
  await waitFor(() => panel.posted.length === 2, "a mesh answer");
  assert.strictEqual(panel.posted[1].name, "cube");
  assert.match(panel.posted[1].error, /not running/);
  panel.fromPage({ type: "mesh", name: 3 }); // malformed: ignored
  panel.fromPage({ type: "eval", code: "1" });
  await sleep(50);
  assert.strictEqual(panel.posted.length, 2);
}

/** A change event carrying the whole new text, as VS Code sends for an edit. */
function edit(vscode, document, text) {
  const lines = document.getText().split("\n");
  const end = new vscode.Position(lines.length - 1, lines.at(-1).length);
  const change = { range: new vscode.Range(new vscode.Position(0, 0), end), rangeOffset: 0, rangeLength: document.getText().length, text };
  document.version += 1;
  document.text = text;
  return { document, contentChanges: [change], reason: undefined };
}

function fakeDocument(uri, text) {
  const document = {
    uri, languageId: "mat", version: 1, text, isDirty: false, isClosed: false, fileName: uri.fsPath,
    getText: () => document.text,
  };
  return document;
}

const meshLength = (bytes) => {
  const [vertices, triangles] = [bytes.readUInt32LE(0), bytes.readUInt32LE(4)];
  return { vertices, triangles, expected: 8 + vertices * (3 + 3 + 2 + 4) * 4 + triangles * 3 * 4 };
};

/** The preview against the real server: the document of the text as edited
 * (unsaved edits reach the server through the client's didChange), posted once
 * per burst of edits; texture URLs as webview URIs; meshes; save and reveal;
 * following the active .mat editor. */
async function testPreviewPanel(vscode, calls, example) {
  const folder = fs.mkdtempSync(path.join(require("os").tmpdir(), "matc-preview-"));
  fs.cpSync(path.join(path.dirname(example), "textures"), path.join(folder, "textures"), { recursive: true });
  const file = path.join(folder, "masks.mat");
  const red = fs.readFileSync(example, "utf8");
  fs.writeFileSync(file, red);
  const source = vscode.Uri.file(file);
  const document = fakeDocument(source, red);
  calls.fire.opened(document); // the client sends didOpen: the server holds the text

  await withTimeout(calls.commands.get("matc.openPreview")(source), 20000, "matc.openPreview");
  const panel = calls.panels.find((p) => p.viewType === "matc.preview");
  checkPreviewPage(vscode, panel, folder);
  assert.strictEqual(panel.title, "3D: masks.mat");
  const first = panel.posted.at(-1);
  assert.strictEqual(first.type, "document");
  assert.ok(first.document.ok, JSON.stringify(first.document.diagnostics));
  const [material] = first.document.materials;
  assert.strictEqual(material.name, "RedWood");
  assert.deepStrictEqual(material.params[0].default, [1, 0, 0, 1]);
  assert.deepStrictEqual(
    material.program.samplers.map((s) => s.url.split("?")[0]),
    ["wood.png", "mask.png"].map((n) => `vscode-webview-resource://${path.join(folder, "textures", n)}`),
  );
  assert.ok(material.program.samplers.every((s) => /\?v=\d+-\d+$/.test(s.url)), "each URL carries its file's stamp");
  assert.ok(panel.webview.options.localResourceRoots.some((r) => r.path === path.join(folder, "textures")));

  // A reloaded page says "ready": the latest document again.
  panel.fromPage({ type: "ready" });
  assert.deepStrictEqual(panel.posted.at(-1), first);

  // Meshes from the server, in payload.mesh_buffer's layout; an unknown name is refused.
  for (const name of ["cube", "teapot"]) {
    const count = panel.posted.length;
    panel.fromPage({ type: "mesh", name });
    await waitFor(() => panel.posted.length > count, `the ${name} mesh`);
    const answer = panel.posted.at(-1);
    assert.strictEqual(answer.name, name);
    const { vertices, triangles, expected } = meshLength(Buffer.from(answer.base64, "base64"));
    assert.ok(vertices > 0 && triangles > 0);
    assert.strictEqual(Buffer.from(answer.base64, "base64").length, expected, `${name}: the buffer's length`);
  }
  const beforeTorus = panel.posted.length;
  panel.fromPage({ type: "mesh", name: "torus" });
  await waitFor(() => panel.posted.length > beforeTorus, "the torus refusal");
  assert.match(panel.posted.at(-1).error, /no mesh 'torus'/);

  // A node preview's program, which documents leave out: asked for by name,
  // compiled by the server (matc.viewNode), its textures as webview URIs.
  assert.ok(material.nodes.length > 0 && material.nodes.every((n) => !("program" in n)));
  const beforeNode = panel.posted.length;
  panel.fromPage({ type: "node", material: "RedWood", name: "red" });
  await waitFor(() => panel.posted.length > beforeNode, "the node program");
  const nodeAnswer = panel.posted.at(-1);
  assert.deepStrictEqual([nodeAnswer.type, nodeAnswer.material, nodeAnswer.name], ["node", "RedWood", "red"]);
  assert.match(nodeAnswer.program.fragment, /^#version 300 es/);
  assert.ok(nodeAnswer.program.samplers.length > 0);
  assert.ok(nodeAnswer.program.samplers.every((s) => s.url.startsWith("vscode-webview-resource://")));
  const beforeNope = panel.posted.length;
  panel.fromPage({ type: "node", material: "RedWood", name: "nope" });
  await waitFor(() => panel.posted.length > beforeNope, "the answer for no such node");
  assert.strictEqual(panel.posted.at(-1).program, null);

  // A texture the document reads changes on disk: the document again, the
  // texture's URL with the new stamp (the page caches textures by URL).
  const maskFile = path.join(folder, "textures", "mask.png");
  const maskUrl = (doc) => doc.materials[0].program.samplers.find((s) => s.url.includes("mask.png")).url;
  const watcher = calls.watchers.find((w) => w.pattern.includes("png"));
  assert.ok(watcher, "a watcher on image files");
  const beforeTexture = panel.posted.length;
  watcher.changed.fire(vscode.Uri.file(path.join(folder, "textures", "unread.png")));
  await sleep(300);
  assert.strictEqual(panel.posted.length, beforeTexture, "an image the document does not read changes nothing");
  fs.copyFileSync(path.join(folder, "textures", "wood.png"), maskFile);
  watcher.changed.fire(vscode.Uri.file(maskFile));
  await waitFor(() => panel.posted.length > beforeTexture, "the document after a texture change");
  const retextured = panel.posted.at(-1).document;
  assert.notStrictEqual(maskUrl(retextured), maskUrl(first.document));
  assert.strictEqual(maskUrl(retextured).split("?")[0], maskUrl(first.document).split("?")[0]);

  // Three quick edits, not saved: one new document, ~150 ms after the last,
  // compiled from the text in the editor (the disk still says red).
  const blue = red.replace("vec4(1, 0, 0, 1)", "vec4(0, 0, 1, 1)");
  const before = panel.posted.length;
  for (const text of [red.replace("vec4(1, 0, 0, 1)", "vec4(0, 1, 0, 1)"), red, blue]) {
    calls.fire.changed(edit(vscode, document, text));
    await sleep(40);
  }
  assert.strictEqual(panel.posted.length, before, "nothing while typing goes on");
  await waitFor(() => panel.posted.length > before, "a document after the edits");
  await sleep(300);
  assert.strictEqual(panel.posted.length, before + 1, "one document for the burst of edits");
  assert.deepStrictEqual(panel.posted.at(-1).document.materials[0].params[0].default, [0, 0, 1, 1]);
  assert.strictEqual(fs.readFileSync(file, "utf8"), red, "nothing was saved");

  // A broken edit goes to the page too: its diagnostics, no materials.
  calls.fire.changed(edit(vscode, document, blue.replace("color = patch", "color = nope")));
  await waitFor(() => panel.posted.length > before + 1, "the broken document");
  const broken = panel.posted.at(-1).document;
  assert.strictEqual(broken.ok, false);
  assert.deepStrictEqual(broken.materials, []);
  assert.ok(broken.diagnostics.some((d) => d.code === "E012" && /nope/.test(d.message)), JSON.stringify(broken.diagnostics));

  // A line link (1-based) selects that line in the editor.
  panel.fromPage({ type: "reveal", line: 12 });
  await waitFor(() => calls.shown.at(-1)?.document.uri.fsPath === file, "the revealed line");
  assert.strictEqual(calls.shown.at(-1).options.selection.start.line, 11);

  // "Save…": a dialog beside the .mat file, with the shader's base name only.
  calls.saveTarget = vscode.Uri.file(path.join(folder, "chosen.frag"));
  panel.fromPage({ type: "saveShader", name: "../../RedWood.frag", text: "void main() {}\n" });
  await waitFor(() => calls.written.length === 1, "the shader written");
  assert.strictEqual(calls.saveDialogs[0].defaultUri.path, path.join(folder, "RedWood.frag"));
  assert.strictEqual(fs.readFileSync(path.join(folder, "chosen.frag"), "utf8"), "void main() {}\n");
  calls.saveTarget = undefined; // cancelled: nothing written
  panel.fromPage({ type: "saveShader", name: "RedWood.vert", text: "x" });
  await sleep(50);
  assert.strictEqual(calls.written.length, 1);

  // The preview follows the active .mat editor, not other files, and does not
  // ask again when the shown document is focused.
  const settled = panel.posted.length;
  calls.fire.activeEditor({ document: { uri: source, languageId: "mat" } });
  calls.fire.activeEditor({ document: { uri: vscode.Uri.file("/x.glsl"), languageId: "glsl" } });
  await sleep(300);
  assert.strictEqual(panel.posted.length, settled);
  const basic = vscode.Uri.file(path.join(path.dirname(example), "basic.mat"));
  calls.fire.activeEditor({ document: { uri: basic, languageId: "mat" } });
  await waitFor(() => panel.posted.length > settled, "the followed document");
  assert.strictEqual(panel.title, "3D: basic.mat");
  assert.strictEqual(panel.posted.at(-1).document.file, "basic.mat");
  assert.strictEqual(panel.posted.at(-1).document.materials[0].name, "Stone");
  // Edits to the document no longer shown change nothing.
  calls.fire.changed(edit(vscode, document, red));
  await sleep(300);
  assert.strictEqual(panel.posted.length, settled + 1);
}

async function waitFor(condition, what, ms = 20000) {
  const deadline = Date.now() + ms;
  while (!condition()) {
    if (Date.now() > deadline) throw new Error(`timeout: ${what}`);
    await new Promise((resolve) => setTimeout(resolve, 20));
  }
}

/** The pages take webview.cspSource as it is (several sources, quoted
 * keywords) and refuse what would end the directive or weaken the policy. */
function testCspSources() {
  const dist = path.resolve(__dirname, "..", "dist");
  const { previewHtml } = require(path.join(dist, "previewView.js"));
  const { graphHtml } = require(path.join(dist, "graphView.js"));
  const nonce = "dGVzdC1ub25jZS0xMjM0NTY3OA==";
  const preview = (cspSource) => previewHtml({ nonce, cspSource, scriptUri: "https://x/v.js", styleUri: "https://x/v.css" });
  const graph = (cspSource) => graphHtml(null, nonce, cspSource);
  for (const good of [CSP_SOURCE, "https://*.vscode-resource.vscode-cdn.net", "vscode-webview://stub", "file:", "https://a.b:8080/x/"]) {
    assert.ok(preview(good).includes(`img-src ${good} data: blob:; style-src ${good} 'nonce-`), good);
    assert.ok(graph(good).includes(`img-src ${good}; style-src 'nonce-`), good);
  }
  const bad = [
    "", "'self'  https://a", "https://a; script-src *", "https://a\nscript-src *", "'unsafe-inline'",
    "'self' 'unsafe-eval'", 'https://a" onload="x', "https://a,script-src *", "https://a<b", "'self\t'",
  ];
  for (const source of bad) {
    assert.throws(() => preview(source), /previewHtml: not a list of CSP sources/, JSON.stringify(source));
    assert.throws(() => graph(source), /graphHtml: not a list of CSP sources/, JSON.stringify(source));
  }
  console.log("ok - the webview pages take VS Code's real cspSource and refuse sources that would change the policy");
}

(async () => {
  testCspSources();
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
