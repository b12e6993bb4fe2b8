"""A `.mtlx` file as a tree of elements that know where they start, read with
the standard library's expat (ElementTree forgets lines) and defended as
untrusted input: a document type declaration (and so every entity
declaration, the billion laughs among them) is refused, as are files past
`MAX_CHARS` and elements nested past `MAX_DEPTH`. MaterialX documents need
none of these: a `<materialx>` holds nodegraphs, which hold nodes, which hold
inputs.

    read_xml('<materialx><add name="a" type="float"/></materialx>')
      ->  Element("materialx", {}, [Element("add", {"name": "a", ...}, [], Span(11, 15))],
                  Span(0, 10))

A problem is an `XmlError`: a message and the character offset it is at.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from xml.parsers import expat

from matc.syntax.source import Span

MAX_CHARS = 16 * 1024 * 1024  # far past any real material; a bound on time and memory
MAX_DEPTH = 64  # a MaterialX document nests four or five deep


@dataclass
class Element:
    """One XML element: its tag, attributes, children and the span of `<tag`."""

    tag: str
    attrs: dict[str, str]
    children: list[Element] = field(default_factory=list)
    span: Span = Span(0, 0)

    def get(self, name: str) -> str:
        return self.attrs.get(name, "")


class XmlError(Exception):
    def __init__(self, message: str, offset: int) -> None:
        super().__init__(message)
        self.message = message
        self.offset = offset


class _Offsets:
    """Character offsets from expat's UTF-8 byte offsets, which only grow, in
    one sweep (decoding only what lies between two asked-for offsets)."""

    def __init__(self, text: str) -> None:
        self.data = text.encode("utf-8", "surrogatepass")
        self.ascii = text.isascii()
        self.byte = 0
        self.char = 0

    def char_at(self, byte: int) -> int:
        if self.ascii:
            return byte
        if byte < self.byte:  # an error reported behind the last element: decode afresh
            return len(self.data[:byte].decode("utf-8", "replace"))
        self.char += len(self.data[self.byte : byte].decode("utf-8", "replace"))
        self.byte = byte
        return self.char


class _Reader:
    def __init__(self, text: str) -> None:
        self.text = text
        self.offsets = _Offsets(text)
        self.parser = expat.ParserCreate()
        self.parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
        self.parser.StartDoctypeDeclHandler = self._doctype
        self.parser.EntityDeclHandler = self._entity
        self.parser.StartElementHandler = self._start
        self.parser.EndElementHandler = self._end
        self.parser.ordered_attributes = False
        self.stack: list[Element] = []
        self.root: Element | None = None

    def _here(self) -> int:
        return self.offsets.char_at(max(self.parser.CurrentByteIndex, 0))

    def _doctype(self, *_: object) -> None:
        here = self._here()  # expat is past the name: point at `<!DOCTYPE`
        start = self.text.rfind("<!DOCTYPE", 0, here + 1)
        raise XmlError(
            "a document type declaration (<!DOCTYPE ...>) is not allowed: MaterialX "
            "documents have none, and its entities could expand without bound",
            start if start >= 0 else here,
        )

    def _entity(self, *_: object) -> None:
        raise XmlError("an entity declaration is not allowed", self._here())

    def _start(self, tag: str, attrs: dict[str, str]) -> None:
        if len(self.stack) >= MAX_DEPTH:
            raise XmlError(f"elements nest deeper than {MAX_DEPTH} levels", self._here())
        start = self._here()
        element = Element(tag, attrs, [], Span(start, start + 1 + len(tag)))
        if self.stack:
            self.stack[-1].children.append(element)
        else:
            self.root = element
        self.stack.append(element)

    def _end(self, _tag: str) -> None:
        self.stack.pop()

    def read(self, text: str) -> Element:
        try:
            self.parser.Parse(text, True)
        except expat.ExpatError as error:
            message = expat.ErrorString(error.code) if error.code else str(error)
            raise XmlError(f"malformed XML: {message}", self._here()) from None
        assert self.root is not None  # expat refuses a document without an element
        return self.root


def read_xml(text: str) -> Element:
    """The root element of `text`; XmlError when it is not a plain XML document."""
    if len(text) > MAX_CHARS:
        raise XmlError(f"the file is larger than {MAX_CHARS // (1024 * 1024)} MiB", 0)
    return _Reader(text).read(text)
