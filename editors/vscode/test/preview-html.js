// Writes the "Open 3D Preview" page to stdout, from the built dist/previewView.js
// (the same code the extension bundles), for the browser tests in
// tests/test_vscode.py. Reads {nonce, cspSource, scriptUri, styleUri} as JSON on stdin.
"use strict";
const fs = require("fs");
const path = require("path");

const { previewHtml } = require(path.resolve(__dirname, "..", "dist", "previewView.js"));
process.stdout.write(previewHtml(JSON.parse(fs.readFileSync(0, "utf8"))));
