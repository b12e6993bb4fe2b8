// Loads dist/extension.js with a stubbed `vscode` module (no VS Code download)
// and checks that activate() registers the commands, the matc-glsl provider,
// reports a server that cannot start, and (when ../../.venv/bin/matc exists)
// gets generated GLSL from the real language server.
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
  const calls = { commands: new Map(), providers: new Map(), errors: [], warnings: [], tasks: [] };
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
    ViewColumn: { Active: -1, Beside: -2, One: 1 },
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
      onDidChangeActiveTextEditor: new EventEmitter().event,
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
      onDidSaveTextDocument: new EventEmitter().event,
      onWillSaveTextDocument: new EventEmitter().event,
      onDidChangeWorkspaceFolders: new EventEmitter().event,
      getWorkspaceFolder: () => undefined,
      createFileSystemWatcher: () => deep("FileSystemWatcher"),
    },
    tasks: { executeTask: async (task) => { calls.tasks.push(task); } },
    languages: { setTextDocumentLanguage: async (d) => d },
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

async function testMissingServer() {
  const { vscode, calls } = makeVscode({ "matc.server.path": "/nonexistent/matc-lsp", "matc.server.args": ["lsp", "--stdio"] });
  const extension = loadExtension(vscode);
  assert.strictEqual(typeof extension.activate, "function", "activate is exported");
  assert.strictEqual(typeof extension.deactivate, "function", "deactivate is exported");
  const context = makeContext();
  await withTimeout(extension.activate(context), 10000, "activate");
  assert.ok(calls.commands.has("matc.showGlsl"), "matc.showGlsl registered");
  assert.ok(calls.commands.has("matc.build"), "matc.build registered");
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
  await withTimeout(extension.deactivate(), 10000, "deactivate");
  console.log("ok - the real matc server starts and matc.showGlsl returns the fragment shader");
}

(async () => {
  await testMissingServer();
  await testRealServer();
})().then(
  () => process.exit(0),
  (error) => {
    console.error("not ok -", error && error.stack ? error.stack : error);
    process.exit(1);
  },
);
