// Copies the viewer that `matc view` serves (compiler/view/assets/viewer.js and
// viewer.css) into dist/viewer/, where the 3D preview's webview loads it from:
// one viewer for the browser and the editor, never a second copy in git.
"use strict";
const fs = require("fs");
const path = require("path");

const assets = path.resolve(__dirname, "..", "..", "..", "compiler", "view", "assets");
const out = path.resolve(__dirname, "..", "dist", "viewer");
fs.mkdirSync(out, { recursive: true });
for (const name of ["viewer.js", "viewer.css"]) {
  fs.copyFileSync(path.join(assets, name), path.join(out, name));
}
