// The "matc: Open 3D Preview" webview page and its messages: pure (no `vscode`
// import), so the tests build it with esbuild and load it in a real browser.
// The page runs the viewer of `matc view` (compiler/matc/view/assets/viewer.js and
// viewer.css, copied into dist/viewer/ by the build) with its "vscode"
// transport; viewer.js's header comment and compiler/matc/view/payload.py's
// docstring are the contract.
import { attribute, checkNonce, checkSources, pageHtml, scriptJson } from "./webviewPage";

/** A texture the page loads: `url` is the server's file: URI, then the webview's. */
export interface Sampler {
  name: string;
  unit: number;
  path: string;
  url: string;
}

export interface Program {
  samplers: Sampler[];
}

/** The server's `matc.viewDocument` answer (a matc-view document), as far as the
 * extension reads it; the page reads the rest. */
export interface ViewDocument {
  format: "matc-view";
  version: number;
  file: string;
  ok: boolean;
  diagnostics: unknown[];
  // A node's program comes on demand (a {type: "node"} message), not in the document.
  materials: { name: string; program: Program; nodes: { program?: Program }[] }[];
  meshes: string[];
}

/** Extension -> page. */
export type ToPage =
  | { type: "document"; document: ViewDocument }
  | { type: "mesh"; name: string; base64: string }
  | { type: "mesh"; name: string; error: string }
  | { type: "environment"; url: string; base64: string }
  | { type: "environment"; url: string; error: string }
  | { type: "node"; material: string; name: string; program: Program | null }
  | { type: "node"; material: string; name: string; error: string };

/** Page -> extension. `line` is 1-based, as the document's lines are. */
export type FromPage =
  | { type: "ready" }
  | { type: "mesh"; name: string }
  | { type: "environment"; url: string }
  | { type: "node"; material: string; name: string }
  | { type: "scene"; name: string | null }
  | { type: "saveShader"; name: string; text: string }
  | { type: "reveal"; line: number };

type Json = Record<string, unknown>;

const isObject = (v: unknown): v is Json => typeof v === "object" && v !== null && !Array.isArray(v);

export function isProgram(v: unknown): v is Program {
  return isObject(v) && Array.isArray(v.samplers) && v.samplers.every((s) => isObject(s) && typeof s.url === "string");
}

export function isViewDocument(value: unknown): value is ViewDocument {
  return (
    isObject(value) && value.format === "matc-view" && typeof value.ok === "boolean" &&
    typeof value.file === "string" && Array.isArray(value.diagnostics) && Array.isArray(value.materials) &&
    value.materials.every(
      (m) => isObject(m) && isProgram(m.program) && Array.isArray(m.nodes) && m.nodes.every((n) => isObject(n) && (n.program === undefined || isProgram(n.program))),
    )
  );
}

/** The page's message, or undefined for anything malformed (the page is not trusted). */
export function fromPage(value: unknown): FromPage | undefined {
  if (!isObject(value)) return undefined;
  switch (value.type) {
    case "ready":
      return { type: "ready" };
    case "mesh":
      return typeof value.name === "string" ? { type: "mesh", name: value.name } : undefined;
    case "environment":
      // a scene's data as a program names it: environment/SCENE.bin, SCENE an identifier
      return typeof value.url === "string" && /^environment\/[A-Za-z_][A-Za-z0-9_]*\.bin$/.test(value.url)
        ? { type: "environment", url: value.url }
        : undefined;
    case "node":
      return typeof value.material === "string" && typeof value.name === "string"
        ? { type: "node", material: value.material, name: value.name }
        : undefined;
    case "scene":
      // a written scene's name (an identifier), or null: the default
      return value.name === null || (typeof value.name === "string" && /^[A-Za-z_][A-Za-z0-9_]*$/.test(value.name))
        ? { type: "scene", name: value.name as string | null }
        : undefined;
    case "saveShader":
      return typeof value.name === "string" && typeof value.text === "string"
        ? { type: "saveShader", name: value.name, text: value.text }
        : undefined;
    case "reveal":
      return Number.isInteger(value.line) && (value.line as number) >= 1 ? { type: "reveal", line: value.line as number } : undefined;
    default:
      return undefined;
  }
}

function programs(document: ViewDocument): Program[] {
  return document.materials.flatMap((m) => [
    m.program,
    ...m.nodes.flatMap((n) => (n.program ? [n.program] : [])),
  ]);
}

/** Every texture URL the document names (lit programs and node previews). */
export function samplerUrls(document: ViewDocument): string[] {
  return [...new Set(programs(document).flatMap((p) => p.samplers.map((s) => s.url)))];
}

/** A copy of `program` with each sampler's url passed through `map`. */
export function mapProgramUrls(program: Program, map: (url: string) => string): Program {
  const copy = JSON.parse(JSON.stringify(program)) as Program;
  for (const sampler of copy.samplers) sampler.url = map(sampler.url);
  return copy;
}

/** A copy of `document` with each sampler's url passed through `map`. */
export function mapSamplerUrls(document: ViewDocument, map: (url: string) => string): ViewDocument {
  const copy = JSON.parse(JSON.stringify(document)) as ViewDocument;
  for (const program of programs(copy)) {
    for (const sampler of program.samplers) sampler.url = map(sampler.url);
  }
  return copy;
}

/** A document that does not compile, whose one error says why there is no
 * shader (no server, a failed request): the page shows it in its overlay and
 * keeps drawing what it drew. */
export function problemDocument(file: string, message: string): ViewDocument {
  const diagnostic = { severity: "error", code: "matc", message, line: 1, column: 1, text: message };
  return {
    format: "matc-view",
    version: 1,
    file,
    ok: false,
    diagnostics: [diagnostic],
    materials: [],
    meshes: ["sphere", "cube", "cylinder", "teapot", "plane"],
  };
}

export interface PreviewPage {
  nonce: string; // 16+ base64 characters, new for each page
  cspSource: string; // webview.cspSource: where styles and images may come from (one or more sources)
  scriptUri: string; // viewer.js and viewer.css as the webview loads them
  styleUri: string;
}

/** What the page's boot JSON holds: the viewer's transport, no material forced. */
export const BOOT = { transport: "vscode", material: null } as const;

/** The whole page: a strict CSP (nothing remote, no eval, the one script only
 * with `nonce`, styles and images only from `cspSource` — data: and blob: images
 * too), one #matc-viewer div, the boot JSON, viewer.css and viewer.js. */
export function previewHtml(page: PreviewPage): string {
  const { nonce, cspSource } = page;
  checkNonce("previewHtml", nonce);
  const sources = checkSources("previewHtml", cspSource);
  return pageHtml({
    nonce,
    policy: { img: [...sources, "data:", "blob:"], style: sources },
    meta: ['<meta name="color-scheme" content="dark">'],
    title: "matc 3D preview",
    head: `<link rel="stylesheet" nonce="${nonce}" href="${attribute(page.styleUri)}">`,
    body: `<div id="matc-viewer"></div>
<script id="matc-boot" type="application/json">${scriptJson(BOOT)}</script>
<script nonce="${nonce}" src="${attribute(page.scriptUri)}"></script>`,
  });
}
