"""The nodes of a MaterialX graph as `.mat` bindings, one block (a material's
or a custom node's body) at a time.

Each MaterialX node reached from the block's outputs becomes one binding named
after it (`<multiply name="tinted">` -> `tinted = ...`; a name taken twice gets
`_1`), its inputs written as what they connect to: another node's binding
(`nodename`, with `output` picking a component of a `separate3` or an output of
a custom node), the block's params or ports (`interfacename`), a nodegraph's
output (`nodegraph`), a value, then `channels` as a swizzle. The node itself is
its mapping (materialx_names): a primitive or std node called with MaterialX's
inputs as its ports (an input the document leaves out takes its definition's
default), a construct (`vec3(...)`, `.x`, a literal), a custom node,
MaterialX's own nodegraph of the node written in place (an instance region
whose interface is the node's inputs; what it reports is placed at the node),
or a placeholder where nothing maps: a constant of the node's type, beside a
comment and a diagnostic naming what was not imported.

    <multiply name="tinted" type="color3"> in1 -> img, in2 interfacename="tint"
      ->  tinted = img * tint

Order does not matter (bindings are order-independent); the bindings follow
the document. Cycles are found here (an iterative Tarjan) and each member
becomes a placeholder, so the rest still compiles.
"""

from __future__ import annotations

from matc.interop.library import PATH, Origin
from matc.interop.materialx_coverage import Definition, Input, mapping
from matc.interop.materialx_import_defs import NodeDef, pick
from matc.interop.materialx_import_text import (
    NUMBERS,
    SWIZZLE,
    Context,
    Custom,
    Key,
    Region,
    call_text,
    conversion,
    cut,
    file_text,
    paren,
    region_of,
    required,
    safe_name,
    same_value,
    unported,
    value_text,
)
from matc.interop.materialx_import_xml import Element
from matc.interop.materialx_names import BY_MATERIALX, WIDTHS, Construct, Name
from matc.interop.materialx_texture import import_options
from matc.ir.types import type_name
from matc.resolve.order import cycle_path, strongly_connected
from matc.syntax.printer import expression
from matc.syntax.unparse import constant, fresh_name

# MaterialX's nodes that pass their `in` through (a graph's organisation; why
# `dot` pairs with no matc node is in materialx_names.NOT_BY_POSITION).
PASS_THROUGH = frozenset({"dot"})
CONNECTIONS = frozenset({"nodename", "nodegraph", "interfacename", "output", "channels"})
# MaterialX nodes .mat knowingly has nothing for, and why (E042's message;
# any other node without a mapping is "has no node for it").
_HEX = (
    "three samples of the image per hexagonal cell, each randomly rotated, scaled "
    "and offset, blended by the cell weights (MaterialX implements it in shading "
    "code, with no nodegraph .mat could follow)"
)
WHY_NOT: dict[str, str] = {
    "hextiledimage": f".mat has no hex-tiling texture node: {_HEX}; a tiledimage "
    "of the same file tiles it without the blend",
    "hextilednormalmap": f".mat has no hex-tiling texture node: {_HEX}, of a normal map",
}
INLINE_DEPTH = 8  # MaterialX's graphs use graphs a few deep; a bound against a loop


class Block:
    """The bindings of one material or custom node body."""

    def __init__(
        self, context: Context, taken: set[str], keywords: frozenset[str], params: bool
    ) -> None:
        self.c = context
        self.make_params = params  # a material's interface inputs become params
        self.declared: list[tuple[int, str]] = []  # (offset in the .mtlx, param statement)
        self.taken = taken
        self.keywords = keywords
        self.names: dict[Key, str] = {}
        self.exprs: dict[Key, str] = {}
        self.notes: dict[Key, str] = {}  # a placeholder's comment
        self.deps: dict[Key, list[Key]] = {}
        self.interface: dict[Key, str | None] = {}  # (region, interface input) -> param or port
        self.pending: list[Key] = []
        self.current: Key = ("", "")
        # MaterialX's own graphs written in place of a node (tiledimage's): each
        # an instance region, by name, and the document's node it stands in for.
        self.instances: dict[str, Region] = {}
        self.anchors: dict[str, Element] = {}
        # Where each texture option was set (T): (node key, input) -> the document's input.
        self.option_at: dict[tuple[Key, str], Element] = {}
        self.set_by_caller: set[Key] = set()  # (instance, input) the node gave a value

    @property
    def params(self) -> list[str]:
        """The params, in the document's order of their interface inputs."""
        return [text for _, text in sorted(self.declared)]

    # ---- references ----

    def name_of(self, key: Key) -> str:
        if key not in self.names:
            stem = safe_name(key[1], self.keywords)
            self.names[key] = stem if self.take(stem) else fresh_name(stem, self.taken)
            self.pending.append(key)
        return self.names[key]

    def take(self, name: str) -> bool:
        if name in self.taken:
            return False
        self.taken.add(name)
        return True

    def connection(self, region: Region, element: Element) -> str | None:
        """What an input (or an output element) carries, channels applied; None: nothing."""
        base = self._source(region, element)
        channels = element.get("channels")
        if base is None or not channels:
            return base
        if not SWIZZLE.fullmatch(channels):
            self.c.report("E043", element, f"channels '{channels}' are not a swizzle .mat has")
            return base
        return f"{paren(base)}.{channels}"

    def _source(self, region: Region, element: Element) -> str | None:
        if element.get("interfacename"):
            return self._interface(region, element)
        if element.get("nodename"):
            return self._node(region, element.get("nodename"), element)
        if element.get("nodegraph"):
            return self._graph_output(element)
        if "value" in element.attrs and element.get("type") == "filename":
            return file_text(self.c, region, element)
        if "value" in element.attrs:
            text = value_text(element.get("type"), element.get("value"))
            if text is None:
                what = f"value '{element.get('value')}' of type '{element.get('type')}'"
                self.c.report("E043", element, f"{what} is not a value .mat has")
            return text
        return None

    def _interface(self, region: Region, element: Element) -> str | None:
        key = (region.name, element.get("interfacename"))
        declared = region.interface.get(key[1])
        if key not in self.interface and declared is not None and self.make_params:
            self.interface[key] = self._param(region, declared)
        if key not in self.interface:
            self._broken(element, f"interfacename '{key[1]}'", region)
            return None
        return self.interface[key]

    def _param(self, region: Region, declared: Element) -> str | None:
        """An interface input as a param of the material (a file as its path)."""
        type_, value = declared.get("type"), declared.attrs.get("value")
        if type_ == "filename":
            return file_text(self.c, region, declared)
        if type_ not in WIDTHS:
            return unported(self.c.report, declared, type_, value)
        name = safe_name(declared.get("name"), self.keywords)
        name = name if self.take(name) else fresh_name(name, self.taken)
        default = value_text(type_, value) if value is not None else None
        if value is not None and default is None:
            self.c.report("E043", declared, f"value '{value}' is not a {type_}")
        tail = f" = {default}" if default is not None else ""
        self.declared.append(
            (declared.span.start, f"param {name}: {type_name(WIDTHS[type_])}{tail}")
        )
        return name

    def _node(self, region: Region, name: str, element: Element) -> str | None:
        target = region.nodes.get(name)
        if target is None:
            return self._broken(element, f"nodename '{name}'", region)
        output = element.get("output")
        many = self._outputs_through_graph(region, target, output)
        if many is not None:
            return many
        key = (region.name, name)
        self.deps.setdefault(self.current, []).append(key)
        text = self.name_of(key)
        if not output or target.get("type") != "multioutput":
            return text
        if target.tag.startswith("separate"):  # outx, outr: the component
            return f"{text}.{output[-1]}" if SWIZZLE.fullmatch(output[-1]) else text
        if self.c.customs(target) is None:  # a placeholder stands for every output
            return text
        return f"{text}.{safe_name(output, self.keywords)}"

    def _graph_output(self, element: Element) -> str | None:
        graph = self.c.regions.get(element.get("nodegraph"))
        if graph is None or not graph.name:
            return self._broken(element, f"nodegraph '{element.get('nodegraph')}'", None)
        wanted = element.get("output") or next(iter(graph.outputs), "")
        out = graph.outputs.get(wanted)
        if out is None:
            return self._broken(element, f"output '{wanted}' of '{graph.name}'", None)
        return self.connection(graph, out)

    def _broken(self, element: Element, what: str, region: Region | None) -> str | None:
        """Reports a connection to nothing; None, for the caller to return."""
        where = f" in '{region.name}'" if region is not None and region.name else ""
        self.c.report("E045", element, f"{what} names nothing{where}")
        return None

    # ---- nodes ----

    def region(self, name: str) -> Region:
        return self.instances.get(name) or self.c.regions[name]

    def element(self, key: Key) -> Element:
        return self.region(key[0]).nodes[key[1]]

    def origin(self, key: Key) -> Element:
        """The document's element a binding comes from (for a node of MaterialX's
        own graph, the node written through it)."""
        return self.anchors.get(key[0]) or self.element(key)

    def order(self, key: Key) -> tuple[int, int]:
        """Document order; a library graph's nodes at their anchor, in order."""
        inner = list(self.region(key[0]).nodes).index(key[1]) if key[0] in self.anchors else 0
        return self.origin(key).span.start, inner

    def run(self) -> None:
        """Write every node reached so far and those they reach."""
        while self.pending:
            key = self.pending.pop()
            self.current = key
            self.c.anchor = self.anchors.get(key[0])
            self.exprs[key] = self._node_expr(self.region(key[0]), self.element(key), key)
        self.c.anchor = None
        self._break_cycles()

    def _node_expr(self, region: Region, element: Element, key: Key) -> str:
        type_ = element.get("type")
        if type_ not in WIDTHS and type_ != "multioutput":
            what = f"<{element.tag} name=\"{key[1]}\">'s type '{type_}'"
            return self.placeholder(key, element, "E043", f"{what} is not a type .mat has")
        if element.tag in PASS_THROUGH:
            source = next((c for c in element.children if c.get("name") == "in"), None)
            text = self.connection(region, source) if source is not None else None
            return text if text is not None else self.placeholder(key, element, "E045", "no input")
        custom = self.c.customs(element)
        if custom is not None:
            return self._custom_call(region, element, custom)
        definition = pick(self.c.library.get(element.tag, []), type_, self._given(element))
        name = self._mapping(element, definition)
        if name is None and definition is not None and definition.name in self.c.graphs:
            inlined = self._inlined(region, element, key, definition)
            if inlined is not None:
                return inlined
        if name is None:
            why = WHY_NOT.get(element.tag, ".mat has no node for it")
            message = f"MaterialX node <{element.tag}> is not imported: {why}"
            return self.placeholder(key, element, "E042", message)
        values = self._values(region, element, name, definition)
        return self._write(element, name, values, key)

    def _given(self, element: Element) -> dict[str, str]:
        return {c.get("name"): c.get("type") for c in element.children if c.tag == "input"}

    def _mapping(self, element: Element, definition: NodeDef | None) -> Name | None:
        """The table's entry for the node, through its definition's inputs."""
        inputs = definition.inputs if definition is not None else ()
        typed = Definition(
            definition.name if definition else element.tag,
            element.tag,
            "",
            tuple(Input(i.name, i.type) for i in inputs),
            (("out", element.get("type")),),
        )
        return mapping(typed, self.c.signatures)

    def _values(
        self, region: Region, element: Element, name: Name, definition: NodeDef | None
    ) -> dict[str, str]:
        """Each input's `.mat` text (given, or its definition's default), by
        MaterialX name; inputs `.mat` reads only at their default are reported
        where they are set."""
        ported = {mx for mx, _ in name.ports} | set(name.spelled)
        values: dict[str, str] = {}
        for child in element.children:
            if child.tag != "input":
                continue
            input_name = child.get("name")
            if input_name in name.options or (name.options and input_name == "file"):
                key = (region.name, element.get("name"))
                self._option(region, key, child, definition, values)  # the texture's options (T)
            if input_name in name.options:
                continue
            if input_name not in ported:
                if not self.at_default(child, definition) and not self._unset(region, child):
                    self.c.report("E044", child, self._dropped(element, input_name, name))
                continue
            if input_name in name.spelled:
                values[input_name] = child.get("value")
                continue
            text = self.connection(region, child)
            if text is not None:
                values[input_name] = text
        for mx, _ in name.ports:
            if mx not in values and definition is not None:
                default = self._default(definition, mx)
                if default is not None:
                    values[mx] = default
        return values

    def _option(
        self,
        region: Region,
        key: Key,
        child: Element,
        definition: NodeDef | None,
        values: dict[str, str],
    ) -> None:
        """An option input's raw value (where set to other than its default) into
        `values` under `option:NAME`, and the file's colour space under
        `option:colorspace`; inside MaterialX's own graph (tiledimage's), the
        document's node's input that it is bound to."""
        given = self._given_option(region, child)
        if given is None:
            return
        self.option_at[(key, child.get("name"))] = given
        if child.get("name") == "file":
            space = given.get("colorspace")
            if space:
                values["option:colorspace"] = space
            return
        if CONNECTIONS & set(given.attrs):
            self.c.report(
                "E044",
                given,
                f"input '{child.get('name')}' is connected: .mat's texture options are constants",
            )
        elif "value" in given.attrs and not self.at_default(given, definition):
            values[f"option:{child.get('name')}"] = given.get("value")

    def _given_option(self, region: Region, child: Element) -> Element | None:
        """The element that sets an input: itself, or where it is bound to an
        interface input of MaterialX's own graph, the anchor node's input (None:
        left at the graph's default)."""
        bound = child.get("interfacename")
        if not bound or region.name not in self.anchors:
            return child
        anchor = self.anchors[region.name]
        return next((c for c in anchor.children if c.get("name") == bound), None)

    def _dropped(self, element: Element, input_name: str, name: Name) -> str:
        what = f"input '{input_name}' of <{element.tag} name=\"{element.get('name')}\">"
        if input_name in name.at_default:
            return f"{what} is not imported: .mat takes it only at MaterialX's default"
        return f"{what} is not imported: <{element.tag}> has no such input in .mat"

    def _unset(self, region: Region, child: Element) -> bool:
        """An input of MaterialX's own graph that is not the document's doing:
        a value its authors set (an address mode, place2d's operation order),
        or one bound to an input the node using the graph left at its default
        (the node's own input is reported where it is set)."""
        if region.name not in self.anchors:
            return False
        if not child.get("interfacename"):
            return True
        key = (region.name, child.get("interfacename"))
        return key not in self.set_by_caller or self.interface.get(key) is None

    def at_default(self, child: Element, definition: NodeDef | None) -> bool:
        """An input set to what its definition says anyway (nothing is lost)."""
        own = definition.input(child.get("name")) if definition is not None else None
        if own is None or CONNECTIONS & set(child.attrs) or "value" not in child.attrs:
            return False  # a connection, or no value: not the default (UI attributes aside)
        return own.value is not None and same_value(own.value, child.get("value"))

    def _default(self, definition: NodeDef, input_name: str) -> str | None:
        own = definition.input(input_name)
        if own is None:
            return None
        if own.value is None or own.type == "filename":
            return None  # a geometric default (UV0): the .mat port's default is the same
        return value_text(own.type, own.value)

    def _write(self, element: Element, name: Name, values: dict[str, str], key: Key) -> str:
        if name.construct is not None:
            return self._construct(element, name, values, key)
        signature = self.c.signatures[name.matc]
        if signature.origin is Origin.STD:
            self.c.imports.add(signature.file)
        by_port = {port: values[mx] for mx, port in name.ports if mx in values}
        missing = [p for p, width in signature.ports if width == PATH and p not in by_port]
        if missing:  # a file through a custom node's port: .mat paths are literals
            message = f'<{element.tag} name="{key[1]}"> has no file name .mat can write'
            return self.placeholder(key, element, "E043", message)
        unset = required(signature.name, by_port)
        if unset:  # no definition gave the default (MaterialX's library is missing)
            what = f'input {", ".join(unset)} of <{element.tag} name="{key[1]}"> is not set'
            return self.placeholder(key, element, "E044", f"{what} and its default is unknown")
        width = WIDTHS.get(element.get("type"), 0)
        if 0 < signature.result < width:  # worley's vector3 (F3): the node gives (F1, F2)
            what = f'<{element.tag} name="{key[1]}"> of type {element.get("type")}'
            message = f"{what} is not imported: .mat's {name.matc} gives a vec{signature.result}"
            return self.placeholder(key, element, "E042", message)
        given = self._given(element)
        for mx, port in name.ports:  # a noise's float amplitude of a vector (MaterialX's FA)
            if mx in name.widened and port in by_port and width > 1 and given.get(mx) == "float":
                by_port[port] = f"vec{width}({by_port[port]})"
        text = call_text(signature, by_port)
        if name.options:  # the texture's options after its ports (T)
            text = self._with_options(text, element, values, key)
        return cut(text, signature.result, width)

    def _with_options(self, call: str, element: Element, values: dict[str, str], key: Key) -> str:
        raw = {k[len("option:") :]: v for k, v in values.items() if k.startswith("option:")}
        space = raw.pop("colorspace", "")
        options, problems = import_options(raw, element.get("type"), space)
        for input_name, why in problems:
            what = f"input '{input_name}' of <{element.tag} name=\"{element.get('name')}\">"
            at = self.option_at.get((key, input_name), element)
            self.c.report("E044", at, f"{what} is not imported: {why}")
        if not options:
            return call
        return f"{call[:-1]}, {', '.join(options)})"  # (a texture call ends with its file)

    def _construct(self, element: Element, name: Name, values: dict[str, str], key: Key) -> str:
        inputs = [values.get(mx) for mx, _ in name.ports]
        given = [v for v in inputs if v is not None]
        if name.construct is Construct.CONSTRUCTOR:
            width = WIDTHS[element.get("type")]
            return f"{type_name(width)}({', '.join(v or '0' for v in inputs)})"
        if not given:
            return self.placeholder(key, element, "E044", "the node has no input to take")
        if name.construct is Construct.CONVERSION:
            return conversion(given[0], element)
        if name.construct is Construct.SWIZZLE and "index" in name.spelled:
            index = values.get("index", "0")
            if index not in ("0", "1", "2", "3"):
                return self.placeholder(key, element, "E043", f"index '{index}' is not 0 to 3")
            return f"{paren(given[0])}.{'xyzw'[int(index)]}"
        return given[0]  # separateN (picked where it is read) and constant

    def _inlined(
        self, region: Region, element: Element, key: Key, definition: NodeDef
    ) -> str | None:
        """A node MaterialX implements as a nodegraph of its own (tiledimage):
        that graph's nodes as bindings, its interface the node's inputs."""
        graph = self._instance(region, element, key, definition)
        output = next(iter(graph.outputs.values()), None) if graph is not None else None
        if graph is None or output is None:
            return None
        saved, self.c.anchor = self.c.anchor, self.anchors[graph.name]
        text = self.connection(graph, output)
        self.c.anchor = saved
        return text

    def graph_of(self, region: Region, element: Element) -> Region | None:
        """The instance of MaterialX's own graph a node of `region` is written
        through (the surface writer looks inside for a normalmap); None: none."""
        definition = pick(self.c.library.get(element.tag, []), element.get("type"), {})
        if definition is None or definition.name not in self.c.graphs:
            return None
        return self._instance(region, element, (region.name, element.get("name")), definition)

    def _outputs_through_graph(self, region: Region, target: Element, output: str) -> str | None:
        """One output of a node of several outputs that .mat has no node for and
        MaterialX builds as a graph (gltf_colorimage's outcolor): that output of
        the graph, written in place; None where that is not so."""
        if not output or target.get("type") != "multioutput" or target.tag.startswith("separate"):
            return None
        if self.c.customs(target) is not None:
            return None
        definition = pick(self.c.library.get(target.tag, []), "multioutput", {})
        if definition is None or definition.name not in self.c.graphs:
            return None
        graph = self._instance(region, target, (region.name, target.get("name")), definition, True)
        if graph is None or output not in graph.outputs:
            return None
        saved, self.c.anchor = self.c.anchor, self.anchors[graph.name]
        text = self.connection(graph, graph.outputs[output])
        self.c.anchor = saved
        return text

    def _instance(
        self,
        region: Region,
        element: Element,
        key: Key,
        definition: NodeDef,
        several: bool = False,  # a graph of several outputs, each read on its own
    ) -> Region | None:
        """The graph's nodes as a region of their own, its interface filled from
        the node's inputs (a region per node using it)."""
        if (len(definition.outputs) != 1 and not several) or key[0].count("/") >= INLINE_DEPTH:
            return None
        instance = f"{key[0]}/{key[1]}"  # `/` is in no MaterialX name
        if instance in self.instances:
            return self.instances[instance]
        graph = region_of(self.c.graphs[definition.name], instance)
        self.instances[instance] = graph
        self.anchors[instance] = self.origin(key)
        given = {c.get("name"): c for c in element.children if c.tag == "input"}
        for port in definition.inputs:
            child = given.get(port.name)
            text = self._inlined_input(region, element, child, definition, port.name)
            if text is None and child is None and port.geomprop == "UV0":
                text = "texcoord()"
            self.interface[(instance, port.name)] = text
            if child is not None and child.span.start >= 0:  # the document's, not the library's
                self.set_by_caller.add((instance, port.name))
        return graph

    def _inlined_input(
        self,
        region: Region,
        element: Element,
        child: Element | None,
        definition: NodeDef,
        port: str,
    ) -> str | None:
        """What a node written through MaterialX's graph gives an input of it:
        its connection or value (one `.mat` cannot take is reported here, once),
        else the definition's default."""
        if child is None:
            return self._default(definition, port)
        writable = child.get("type") in WIDTHS or child.get("type") in (*NUMBERS, "filename")
        if writable or "value" not in child.attrs:
            return self.connection(region, child)
        if not self.at_default(child, definition) and not self._feeds_option(definition, port):
            what = f"input '{port}' of <{element.tag} name=\"{element.get('name')}\">"
            self.c.report("E044", child, f"{what} is not imported: it is no .mat value")
        return None

    def _feeds_option(self, definition: NodeDef, port: str) -> bool:
        """An interface input the graph binds to a node's option (tiledimage's
        filtertype to its image's): that node reads it (T: _option)."""
        for node in self.c.graphs[definition.name].children:
            name = BY_MATERIALX.get(node.tag)
            options = name.options if name is not None else ()
            bound = (c for c in node.children if c.get("interfacename") == port)
            if any(c.get("name") in options for c in bound):
                return True
        return False

    def _custom_call(self, region: Region, element: Element, custom: Custom) -> str:
        args = []
        for child in element.children:
            if child.tag != "input":
                continue
            if custom.definition.input(child.get("name")) is None:
                message = f"input '{child.get('name')}' of <{element.tag}> is not in its nodedef"
                self.c.report("E044", child, message)
                continue
            text = self.connection(region, child)
            if text is not None:
                args.append(f"{safe_name(child.get('name'), self.keywords)}: {text}")
        return f"{custom.name}({', '.join(args)})"

    def placeholder(self, key: Key, element: Element, code: str, message: str) -> str:
        """A constant of the node's type in place of what is not imported."""
        self.c.report(code, element, message)
        width = WIDTHS.get(element.get("type"), 1)
        self.notes[key] = f"MaterialX <{element.tag}>: not imported ({code}); a placeholder"
        return expression(constant((0.0,) * width, colours=False))

    def _break_cycles(self) -> None:
        keys = list(self.exprs)
        deps = {k: [d for d in self.deps.get(k, []) if d in self.exprs] for k in keys}
        for component in strongly_connected(keys, deps):
            looped = len(component) > 1 or component[0] in deps[component[0]]
            if not looped:
                continue
            path = cycle_path(component, deps)
            names = " -> ".join(k[1] for k in [*path, path[0]])
            for key in component:
                self.c.anchor = self.anchors.get(key[0])
                self.exprs[key] = self.placeholder(
                    key, self.element(key), "E045", f"a cycle: {names}"
                )
        self.c.anchor = None
