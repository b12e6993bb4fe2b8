// Writes the "Show Node Graph" page to stdout, from the built dist/graphView.js
// (the same code the extension bundles), for the browser tests in
// tests/test_vscode.py. Reads {initial, nonce, cspSource} as JSON on stdin.
"use strict";
const fs = require("fs");
const path = require("path");

const { graphHtml } = require(path.resolve(__dirname, "..", "dist", "graphView.js"));
const { initial, nonce, cspSource } = JSON.parse(fs.readFileSync(0, "utf8"));
process.stdout.write(graphHtml(initial, nonce, cspSource));
