#!/usr/bin/env bash
# Installs code-server (VS Code in a browser, from the npm registry: no VS Code
# or browser download) for tests/test_vscode_real.py, and prints the path of
# its entry script (run it with node) on the last line. Idempotent: a complete
# install is reused (the folder is only renamed into place when done).
#
# Folder: $MATC_CODE_SERVER_DIR, else ~/.cache/matc/code-server-VERSION.
# Needs Node 20 (code-server 4.100.3's engines), npm, a C++ tool chain and the
# node headers (native modules are built here), libkrb5-dev (kerberos) and
# Debian's ripgrep (@vscode/ripgrep would download its binary from outside):
# scripts/setup.sh installs them.
#
# npm 11 runs no install scripts for these packages, and code-server's
# postinstall would download prebuilt binaries anyway: this script does what
# that postinstall does (install VS Code's own dependencies, link node_modules.asar
# and the CLI scripts) and builds each native module with node-gyp.
set -euo pipefail

VERSION=4.100.3
DIR="${MATC_CODE_SERVER_DIR:-$HOME/.cache/matc/code-server-$VERSION}"
ENTRY="$DIR/node_modules/code-server/out/node/entry.js"
MARKER="$DIR/.matc-complete"

fail() { echo "install_code_server: $*" >&2; exit 1; }

if [ -f "$MARKER" ] && [ -f "$ENTRY" ]; then
    echo "$ENTRY"
    exit 0
fi

command -v node >/dev/null || fail "node is missing (Debian: apt-get install nodejs npm)"
command -v npm >/dev/null || fail "npm is missing (Debian: apt-get install npm)"
major="$(node -p 'process.versions.node.split(".")[0]')"
[ "$major" = 20 ] || fail "code-server $VERSION needs Node 20, this is Node $(node -v)"
RG="$(command -v rg)" || fail "ripgrep is missing (Debian: apt-get install ripgrep)"
command -v krb5-config >/dev/null || fail "libkrb5-dev is missing (Debian: apt-get install libkrb5-dev)"
command -v make >/dev/null && command -v g++ >/dev/null || fail "make and g++ are missing (Debian: apt-get install build-essential)"
NODEDIR="${npm_config_nodedir:-$(dirname "$(dirname "$(readlink -f "$(command -v node)")")")}"
[ -f "$NODEDIR/include/node/node_api.h" ] || fail "no node headers under $NODEDIR/include/node (set npm_config_nodedir)"
GYP="$(dirname "$(readlink -f "$(command -v npm)")")/../node_modules/node-gyp/bin/node-gyp.js"
[ -f "$GYP" ] || fail "npm's node-gyp is not at $GYP"

export npm_config_update_notifier=false npm_config_fund=false npm_config_audit=false
NPM=(npm install --ignore-scripts --no-audit --no-fund --loglevel=error)
mkdir -p "$(dirname "$DIR")"
WORK="$(mktemp -d "$DIR.partial.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT

echo "install_code_server: code-server $VERSION into $DIR" >&2
cd "$WORK"
echo '{"name": "matc-code-server", "private": true}' >package.json
"${NPM[@]}" "code-server@$VERSION" >&2

gyp() {  # build the native module in $1 (a folder) from source
    (cd "$1" && node "$GYP" rebuild --nodedir="$NODEDIR" -j 2 >"$WORK/gyp.log" 2>&1) ||
        { tail -30 "$WORK/gyp.log" >&2; fail "building $1 failed"; }
}

SERVER="$WORK/node_modules/code-server"
# argon2 (password hashing; loaded at start-up) through node-pre-gyp, which
# puts the module where argon2 looks for it, never downloading.
(cd "$WORK/node_modules/argon2" && node ../@mapbox/node-pre-gyp/bin/node-pre-gyp rebuild \
    --nodedir="$NODEDIR" >"$WORK/gyp.log" 2>&1) || { tail -30 "$WORK/gyp.log" >&2; fail "building argon2 failed"; }

# What code-server's postinstall.sh does, without its scripts.
cd "$SERVER/lib/vscode"
"${NPM[@]}" --omit=dev >&2
for module in @vscode/spdlog @vscode/deviceid kerberos native-watchdog node-pty; do
    gyp "node_modules/$module"
done
mkdir -p node_modules/@vscode/ripgrep/bin
ln -sfn "$RG" node_modules/@vscode/ripgrep/bin/rg
ln -sfn node_modules node_modules.asar
ln -sfn code-linux.sh bin/remote-cli/code-server
ln -sfn browser-linux.sh bin/helpers/browser.sh
(cd extensions && "${NPM[@]}" --omit=dev >&2)

cd /
XDG_CONFIG_HOME="$WORK/xdg" node "$SERVER/out/node/entry.js" --version >/dev/null || fail "the installed code-server does not start"
touch "$WORK/.matc-complete"
rm -rf "$DIR"
mv "$WORK" "$DIR"
trap - EXIT
echo "$ENTRY"
