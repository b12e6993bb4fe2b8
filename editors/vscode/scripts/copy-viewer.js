// Copies the viewer that `matc view` serves (viewer.js and viewer.css) into
// dist/viewer/, where the 3D preview's webview loads it from: one viewer for the
// browser and the editor, never a second copy in git. The viewer comes from, in
// order: $MATC_VIEWER_ASSETS (a folder), the repository around this folder
// (compiler/matc/view/assets), or the installed matc package (matc/view/assets, found
// by $MATC_PYTHON, else python3), so the extension folder builds on its own too.
"use strict";
const { spawnSync } = require("child_process");
const fs = require("fs");
const path = require("path");

const NAMES = ["viewer.js", "viewer.css"];
const REPOSITORY = path.resolve(__dirname, "..", "..", "..", "compiler", "matc", "view", "assets");

const holdsViewer = (folder) => NAMES.every((name) => fs.existsSync(path.join(folder, name)));

/** The assets folder of the matc package `python` imports, or why there is none. */
function packageAssets(python) {
  const code = "import pathlib, matc.view; print(pathlib.Path(matc.view.__file__).parent / 'assets')";
  const result = spawnSync(python, ["-c", code], { encoding: "utf8" });
  if (result.error) return { why: `${python} did not run (${result.error.code || result.error.message})` };
  if (result.status !== 0) return { why: `${python} cannot import matc` };
  return { folder: result.stdout.trim() };
}

function assets() {
  const given = process.env.MATC_VIEWER_ASSETS;
  if (given) {
    if (holdsViewer(given)) return given;
    fail(`MATC_VIEWER_ASSETS=${given} holds no ${NAMES.join(" and ")}.`);
  }
  if (holdsViewer(REPOSITORY)) return REPOSITORY;
  const python = process.env.MATC_PYTHON || "python3";
  const found = packageAssets(python);
  if (found.folder && holdsViewer(found.folder)) return found.folder;
  fail(
    `the viewer is not in the repository (${REPOSITORY}: this folder is outside the matc ` +
      `repository) and ${found.why || `${found.folder} holds no viewer`}. Set MATC_VIEWER_ASSETS ` +
      "to a folder with viewer.js and viewer.css (matc's compiler/matc/view/assets), or MATC_PYTHON " +
      "to a Python that has matc installed (e.g. /path/to/matc/.venv/bin/python).",
  );
}

function fail(message) {
  console.error(`copy-viewer: ${message}`);
  process.exit(1);
}

const from = assets();
const out = path.resolve(__dirname, "..", "dist", "viewer");
fs.mkdirSync(out, { recursive: true });
for (const name of NAMES) {
  fs.copyFileSync(path.join(from, name), path.join(out, name));
}
console.log(`copy-viewer: ${NAMES.join(", ")} from ${from}`);
