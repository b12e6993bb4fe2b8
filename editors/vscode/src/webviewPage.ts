// The frame both webview pages (graphView.ts, previewView.ts) share: the
// Content-Security-Policy, the <head> around it and the escaping of what goes
// into the HTML. Pure (no `vscode` import), like the pages that use it, so the
// tests can build the pages with esbuild and load them in a browser.

/** What a page may load besides its nonce'd script: `img` and `style` list CSP
 * sources (webview.cspSource, data:, ...); the nonce is always added to styles. */
export interface Policy {
  img: string[];
  style: string[];
}

/** The parts of a page that differ: `meta` goes before the title (as raw
 * lines), `head` after it (the page's style), `body` is the whole body. */
export interface Page {
  nonce: string;
  policy: Policy;
  title: string;
  meta?: string[];
  head: string;
  body: string;
}

/** Throws unless `nonce` could be a fresh base64 nonce: one the CSP would not
 * parse, or that is short enough to guess, would defeat the policy. `who` names
 * the caller in the message. */
export function checkNonce(who: string, nonce: string): void {
  if (!/^[A-Za-z0-9+/=_-]{16,}$/.test(nonce)) {
    throw new Error(`${who}: the nonce must be 16+ base64 characters`);
  }
}

// One CSP source expression (CSP3's grammar, narrowed): `'self'`, a scheme
// (`data:`), or a host with an optional scheme, `*.` prefix, port and path.
// Nothing here can end the directive (`;`), start another policy (`,`), quote
// a keyword such as 'unsafe-inline' or leave the attribute (`"`, `<`).
const SCHEME = "[A-Za-z][A-Za-z0-9+.-]*";
const HOST = "(?:\\*|(?:\\*\\.)?[A-Za-z0-9-]+(?:\\.[A-Za-z0-9-]+)*)";
const SOURCE = new RegExp(
  `^(?:'self'|${SCHEME}:|(?:${SCHEME}://)?${HOST}(?::(?:[0-9]+|\\*))?(?:/[A-Za-z0-9._~%!$&()*+=:@/-]*)?)$`,
);

/** The sources in `sources` (webview.cspSource: one or several, space-separated,
 * e.g. VS Code 1.100's `'self' https://*.vscode-cdn.net`); throws when any would
 * end its directive, add another or weaken the policy. */
export function checkSources(who: string, sources: string): string[] {
  const list = sources.split(" ");
  if (list.some((source) => !SOURCE.test(source))) {
    throw new Error(`${who}: not a list of CSP sources: ${JSON.stringify(sources)}`);
  }
  return list;
}

/** Nothing by default; scripts only with `nonce`; images and styles from `policy`. */
export function contentSecurityPolicy(nonce: string, policy: Policy): string {
  return [
    "default-src 'none'",
    `img-src ${policy.img.join(" ")}`,
    `style-src ${[...policy.style, `'nonce-${nonce}'`].join(" ")}`,
    `script-src 'nonce-${nonce}'`,
  ].join("; ");
}

/** `value` as JSON to put inside a <script>: there "</script>" or "<!--" in a
 * string would end or confuse the script, so every "<" is written escaped. */
export function scriptJson(value: unknown): string {
  return JSON.stringify(value).replace(/</g, "\\u003c");
}

/** `value` escaped for a double-quoted attribute. */
export function attribute(value: string): string {
  return value.replace(/&/g, "&amp;").replace(/"/g, "&quot;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
}

/** The whole document; the caller has checked the nonce (and any sources). */
export function pageHtml(page: Page): string {
  const csp = contentSecurityPolicy(page.nonce, page.policy);
  const meta = (page.meta ?? []).map((line) => `${line}\n`).join("");
  return `<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="${csp}">
<meta name="viewport" content="width=device-width, initial-scale=1">
${meta}<title>${page.title}</title>
${page.head}
</head>
<body>
${page.body}
</body>
</html>
`;
}
