// The "matc: Show Node Graph" webview page: pure (no `vscode` import), so the
// tests build it with esbuild and drive it in a real browser.
import { checkNonce, checkSources, pageHtml, scriptJson } from "./webviewPage";

/** Where a drawn node (an SVG group id) is written: 0-based, UTF-16, as LSP. */
export interface NodeLocation {
  id: string;
  line: number;
  character: number;
}

/** The server's `matc.showGraph` answer when asked for {"nodes": true}. */
export interface GraphView {
  svg: string;
  nodes: NodeLocation[];
}

/** Extension -> page. `imageBase` is the webview URI of the .mat file's folder
 * (texture thumbnails are relative to it); `source` is echoed back on reveal. */
export type ToPage =
  | { type: "graph"; title: string; source: string; svg: string; nodes: NodeLocation[]; imageBase?: string }
  | { type: "error"; title: string; message: string };

/** Page -> extension. */
export type FromPage =
  | { type: "ready" }
  | { type: "reveal"; source: string; id: string; line: number; character: number };

export function isGraphView(value: unknown): value is GraphView {
  const v = value as Partial<GraphView> | null;
  return typeof v === "object" && v !== null && typeof v.svg === "string" && Array.isArray(v.nodes);
}

export function isReveal(value: unknown): value is Extract<FromPage, { type: "reveal" }> {
  const v = value as Record<string, unknown> | null;
  return (
    typeof v === "object" && v !== null && v.type === "reveal" && typeof v.source === "string" &&
    typeof v.id === "string" && Number.isInteger(v.line) && Number.isInteger(v.character)
  );
}

/** The whole page: a strict CSP (nothing remote, scripts and styles only with
 * `nonce`, images only from `cspSource`), the toolbar and the page script, which
 * shows `initial` until the extension answers the page's "ready". */
export function graphHtml(initial: ToPage | null, nonce: string, cspSource: string): string {
  checkNonce("graphHtml", nonce);
  const sources = checkSources("graphHtml", cspSource);
  return pageHtml({
    nonce,
    policy: { img: sources, style: [] },
    title: "matc node graph",
    head: `<style nonce="${nonce}">${STYLE}</style>`,
    body: `<header>
  <span id="title">matc node graph</span>
  <span class="tools">
    <button id="zoom-out" title="Zoom out (-, or Ctrl+wheel)" aria-label="Zoom out">&#x2212;</button>
    <span id="zoom" aria-live="polite">100%</span>
    <button id="zoom-in" title="Zoom in (+, or Ctrl+wheel)" aria-label="Zoom in">+</button>
    <button id="fit" title="Fit to width (0)">Fit</button>
    <button id="actual" title="Actual size (1)">1:1</button>
  </span>
</header>
<div id="status" role="status" hidden></div>
<main id="view"><div id="canvas"><p id="empty">Waiting for the language server&#x2026;</p></div></main>
<script nonce="${nonce}">(${page.toString()})(${scriptJson(initial)});</script>`,
  });
}

// VS Code's theme variables, with fallbacks for a plain browser. The SVG keeps
// its own dark background; the page around it follows the theme.
const STYLE = `
html, body { height: 100%; margin: 0; }
body {
  display: flex; flex-direction: column; overflow: hidden;
  background: var(--vscode-editor-background, #1e1e1e); color: var(--vscode-foreground, #ccc);
  font-family: var(--vscode-font-family, sans-serif); font-size: var(--vscode-font-size, 13px);
}
header {
  display: flex; align-items: center; gap: 8px; padding: 4px 8px;
  border-bottom: 1px solid var(--vscode-panel-border, rgba(128, 128, 128, 0.35));
}
#title { flex: 1; overflow: hidden; text-overflow: ellipsis; white-space: nowrap; opacity: 0.8; }
.tools { display: flex; align-items: center; gap: 4px; }
#zoom { min-width: 3.5em; text-align: center; font-variant-numeric: tabular-nums; }
button {
  border: none; border-radius: 2px; padding: 2px 8px; cursor: pointer; font: inherit;
  background: var(--vscode-button-secondaryBackground, #3a3d41);
  color: var(--vscode-button-secondaryForeground, #fff);
}
button:hover { background: var(--vscode-button-secondaryHoverBackground, #45494e); }
button[aria-pressed="true"] {
  background: var(--vscode-button-background, #0e639c); color: var(--vscode-button-foreground, #fff);
}
button:focus-visible { outline: 1px solid var(--vscode-focusBorder, #007fd4); outline-offset: 1px; }
#status {
  padding: 6px 10px; white-space: pre-wrap;
  background: var(--vscode-inputValidation-errorBackground, #5a1d1d);
  border-bottom: 1px solid var(--vscode-inputValidation-errorBorder, #be1100);
}
main { flex: 1; overflow: auto; }
#canvas { padding: 8px; width: max-content; }
#empty { opacity: 0.7; }
#canvas svg { display: block; border-radius: 4px; }
#canvas.stale svg { opacity: 0.55; }
.matc-node, .cluster { cursor: pointer; }
.matc-node:hover > g > a > path:first-of-type,
.matc-node:focus > g > a > path:first-of-type {
  stroke: var(--vscode-focusBorder, #007fd4); stroke-width: 2px;
}
.matc-node:focus { outline: none; }
`;

declare function acquireVsCodeApi(): {
  postMessage(message: FromPage): void;
  getState(): unknown;
  setState(state: unknown): void;
};

/** The page's script. It is inlined with Function.prototype.toString, so it must
 * use nothing from this module at run time: only its argument and the DOM. */
function page(initial: ToPage | null): void {
  type Graph = Extract<ToPage, { type: "graph" }>;
  interface Saved {
    graph: Graph | null;
    error: string;
    title: string;
    zoom: number | null;
    scroll: [number, number];
  }
  const api = acquireVsCodeApi();
  const byId = <T extends HTMLElement>(id: string): T => document.getElementById(id) as T;
  const view = byId<HTMLElement>("view");
  const canvas = byId<HTMLDivElement>("canvas");
  const status = byId<HTMLDivElement>("status");
  const titleBar = byId<HTMLSpanElement>("title");
  const zoomLabel = byId<HTMLSpanElement>("zoom");
  const fitButton = byId<HTMLButtonElement>("fit");
  const XLINK = "http://www.w3.org/1999/xlink";
  const PADDING = 8; // #canvas padding, px

  let graph: Graph | null = null;
  let error = "";
  let title = "";
  let zoom: number | null = null; // null: fit to width
  let natural = { width: 0, height: 0 };
  let locations = new Map<string, { line: number; character: number }>();

  function save(): void {
    const saved: Saved = { graph, error, title, zoom, scroll: [view.scrollLeft, view.scrollTop] };
    api.setState(saved);
  }

  /** An SVG length in CSS px (Graphviz writes pt). */
  function px(length: string | null): number {
    const m = /^([\d.]+)\s*(px|pt|in|cm|mm)?$/.exec(length ?? "");
    if (!m) return 0;
    const unit: Record<string, number> = { px: 1, pt: 4 / 3, in: 96, cm: 96 / 2.54, mm: 9.6 / 2.54 };
    return parseFloat(m[1]) * unit[m[2] ?? "px"];
  }

  /** An image path resolved against the .mat file's folder, or null when it
   * would load from another origin. */
  function imageUrl(href: string, imageBase: string | undefined): string | null {
    if (!imageBase) return null;
    try {
      const base = new URL(imageBase);
      const url = new URL(href, base);
      return url.protocol === base.protocol && url.origin === base.origin ? url.href : null;
    } catch {
      return null;
    }
  }

  /** Drops what could run or load from elsewhere (the CSP would block it too);
   * keeps ids, classes and titles: the click mapping and tooltips need them. */
  function sanitise(root: Element, imageBase: string | undefined): void {
    const active = "script, foreignObject, set, animate, animateMotion, animateTransform";
    root.querySelectorAll(active).forEach((e) => e.remove());
    for (const element of [root, ...Array.from(root.querySelectorAll("*"))]) {
      for (const attribute of Array.from(element.attributes)) {
        const name = attribute.localName.toLowerCase();
        if (name.startsWith("on")) {
          element.removeAttributeNode(attribute);
        } else if (name === "href" && !attribute.value.startsWith("#")) {
          const url = element.localName === "image" ? imageUrl(attribute.value, imageBase) : null;
          if (url) attribute.value = url;
          else element.removeAttributeNode(attribute);
        }
      }
    }
  }

  function parse(message: Graph): SVGSVGElement | null {
    const doc = new DOMParser().parseFromString(message.svg, "image/svg+xml");
    const root = doc.documentElement;
    if (doc.querySelector("parsererror") || root.localName !== "svg") return null;
    sanitise(root, message.imageBase);
    const box = (root.getAttribute("viewBox") ?? "").split(/[\s,]+/).map(Number);
    natural = {
      width: px(root.getAttribute("width")) || box[2] || 0,
      height: px(root.getAttribute("height")) || box[3] || 0,
    };
    root.removeAttribute("width");
    root.removeAttribute("height");
    return document.importNode(root, true) as unknown as SVGSVGElement;
  }

  function scale(): number {
    if (zoom !== null) return zoom;
    const room = view.clientWidth - 2 * PADDING;
    return natural.width > 0 && room > 0 ? Math.min(1, room / natural.width) : 1;
  }

  function applyZoom(): void {
    const svg = canvas.querySelector("svg");
    const s = scale();
    if (svg) {
      svg.style.width = `${natural.width * s}px`;
      svg.style.height = `${natural.height * s}px`;
    }
    zoomLabel.textContent = `${Math.round(s * 100)}%`;
    fitButton.setAttribute("aria-pressed", String(zoom === null));
  }

  /** Zoom by `factor`, keeping the point under (x, y) (client px) in place. */
  function zoomBy(factor: number, x?: number, y?: number): void {
    const before = scale();
    const after = Math.min(8, Math.max(0.05, before * factor));
    const rect = view.getBoundingClientRect();
    const ax = x === undefined ? view.clientWidth / 2 : x - rect.left;
    const ay = y === undefined ? view.clientHeight / 2 : y - rect.top;
    const cx = (view.scrollLeft + ax - PADDING) / before;
    const cy = (view.scrollTop + ay - PADDING) / before;
    zoom = after;
    applyZoom();
    view.scrollLeft = cx * after + PADDING - ax;
    view.scrollTop = cy * after + PADDING - ay;
    save();
  }

  function setZoom(value: number | null): void {
    zoom = value;
    applyZoom();
    save();
  }

  function showStatus(): void {
    status.hidden = error === "";
    status.textContent = error && graph ? `${error}\nShowing the last diagram that compiled.` : error;
    canvas.classList.toggle("stale", error !== "" && graph !== null);
    titleBar.textContent = title || "matc node graph";
  }

  function showGraph(message: Graph): boolean {
    const svg = parse(message);
    if (!svg) {
      showError(message.title, "matc: the server's diagram is not a readable SVG.");
      return false;
    }
    canvas.replaceChildren(svg);
    locations = new Map(message.nodes.map((n) => [n.id, { line: n.line, character: n.character }]));
    for (const node of Array.from(svg.querySelectorAll<SVGGElement>("g.node, g.cluster"))) {
      if (!locations.has(node.id)) continue;
      const tip = node.querySelector("a")?.getAttributeNS(XLINK, "title");
      node.setAttribute("tabindex", node.classList.contains("cluster") ? "-1" : "0");
      node.setAttribute("role", "button");
      node.setAttribute("aria-label", `${tip ?? node.id} (reveal in the editor)`);
    }
    graph = message;
    title = message.title;
    error = "";
    applyZoom();
    showStatus();
    save();
    return true;
  }

  function showError(newTitle: string, message: string): void {
    title = newTitle || title;
    error = message;
    if (!graph) canvas.replaceChildren();
    showStatus();
    save();
  }

  function show(message: ToPage): void {
    if (message.type === "graph") showGraph(message);
    else showError(message.title, message.message);
  }

  function reveal(target: EventTarget | null): void {
    const node = target instanceof Element ? target.closest("g.node, g.cluster") : null;
    const where = node && canvas.contains(node) ? locations.get(node.id) : undefined;
    if (node && where && graph) {
      api.postMessage({ type: "reveal", source: graph.source, id: node.id, ...where });
    }
  }

  window.addEventListener("message", (event: MessageEvent) => {
    const data = event.data as Partial<ToPage> | null;
    if (data && (data.type === "graph" || data.type === "error")) show(data as ToPage);
  });
  // The diagram's clicks are ours: VS Code's webview host listens for clicks on
  // the window and takes any <a> for a link, and Graphviz wraps each node's
  // shapes in an <a xlink:title> without href, whose .href (an SVGAnimatedString
  // on SVG elements) the host cannot post ("could not be cloned").
  canvas.addEventListener("click", (event) => {
    event.stopPropagation();
    event.preventDefault();
    reveal(event.target);
  });
  canvas.addEventListener("keydown", (event) => {
    if (event.key === "Enter" || event.key === " ") {
      event.preventDefault();
      reveal(event.target);
    }
  });
  view.addEventListener(
    "wheel",
    (event) => {
      if (!event.ctrlKey && !event.metaKey) return; // plain wheel scrolls
      event.preventDefault();
      zoomBy(Math.exp(-event.deltaY * 0.002), event.clientX, event.clientY);
    },
    { passive: false },
  );
  view.addEventListener("scroll", save, { passive: true });
  document.addEventListener("keydown", (event) => {
    if (event.ctrlKey || event.metaKey || event.altKey) return;
    const keys: Record<string, () => void> = {
      "+": () => zoomBy(1.25),
      "=": () => zoomBy(1.25),
      "-": () => zoomBy(0.8),
      "0": () => setZoom(null),
      "1": () => setZoom(1),
    };
    keys[event.key]?.();
  });
  byId("zoom-in").addEventListener("click", () => zoomBy(1.25));
  byId("zoom-out").addEventListener("click", () => zoomBy(0.8));
  fitButton.addEventListener("click", () => setZoom(null));
  byId("actual").addEventListener("click", () => setZoom(1));
  window.addEventListener("resize", () => {
    if (zoom === null) applyZoom();
  });

  // A webview hidden and shown again reloads: what it last showed comes back
  // from its state; the extension answers "ready" with anything newer.
  const saved = api.getState() as Saved | undefined;
  if (saved && (saved.graph || saved.error)) {
    zoom = saved.zoom;
    if (saved.graph) showGraph(saved.graph);
    if (saved.error) showError(saved.title, saved.error);
    view.scrollLeft = saved.scroll[0];
    view.scrollTop = saved.scroll[1];
  } else if (initial) {
    show(initial);
  }
  api.postMessage({ type: "ready" });
}
