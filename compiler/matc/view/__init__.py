"""The live 3D viewer: `matc view` (a local web server), `matc view --export`
(one self-contained HTML page) and the VS Code webview share one viewer script
(assets/viewer.js, WebGL2) fed the document that payload.py builds."""
