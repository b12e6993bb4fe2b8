#!/usr/bin/env bash
# Everything matc needs on a fresh Debian machine: the system tools its tests run
# for real (glslangValidator, Graphviz, Mesa's EGL/llvmpipe, Node.js for the
# VS Code extension; its npm packages install in its test; Debian's Chromium
# for the browser viewer's tests, never a downloaded browser), then a virtualenv
# with the package and its test dependencies. Safe to run again: it only adds
# what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${VENV:-.venv}"

missing=()
command -v glslangValidator >/dev/null || missing+=(glslang-tools)
# the vulkan and wgsl targets' tests: spirv-val, and wgpu on lavapipe (Mesa's Vulkan llvmpipe);
# one apt run with the GL Mesa packages, which mesa-vulkan-drivers pins to the same version
command -v spirv-val >/dev/null || missing+=(spirv-tools)
command -v spirv-opt >/dev/null || missing+=(spirv-tools)  # bench/leanness.py: spirv-opt -O
[ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || missing+=(mesa-vulkan-drivers)
ldconfig -p 2>/dev/null | grep -q 'libvulkan.so.1' || missing+=(libvulkan1)
command -v dot >/dev/null || missing+=(graphviz)
command -v python3 >/dev/null || missing+=(python3)
python3 -c 'import ensurepip, venv' 2>/dev/null || missing+=(python3-venv)
ldconfig -p 2>/dev/null | grep -q 'libEGL_mesa.so' || missing+=(libegl-mesa0 libegl1)
ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1 || missing+=(libgl1-mesa-dri)
command -v npm >/dev/null || missing+=(nodejs npm)  # the VS Code extension's build and tests
command -v chromium >/dev/null || missing+=(chromium)  # the WebGL viewer's tests (driven by playwright)
command -v nvim >/dev/null || missing+=(neovim)  # a second real LSP client (tests/test_neovim.py)
# code-server for tests/test_vscode_real.py (scripts/install_code_server.sh): Debian's
# ripgrep instead of a downloaded one; kerberos and the other native modules build here.
command -v rg >/dev/null || missing+=(ripgrep)
command -v krb5-config >/dev/null || missing+=(libkrb5-dev)
{ command -v make && command -v g++; } >/dev/null || missing+=(build-essential)

if [ "${#missing[@]}" -gt 0 ]; then
    echo "setup: installing Debian packages: ${missing[*]}"
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --upgrade pip
"$VENV/bin/python" -m pip install -q -e '.[test,dev]'
touch "$VENV/.matc-setup"
