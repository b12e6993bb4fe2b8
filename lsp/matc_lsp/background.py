"""Analyses off the event loop: one worker thread analyses the documents, the
loop keeps answering.

Each document has its last finished analysis (its base) and at most one
analysis wanted of a newer text. A newer request supersedes one not started
yet; one already running finishes (an analysis cannot be stopped half way) and
becomes the base, but its diagnostics are published only if its version is
still the document's (matc_lsp.server). All analyses run on the one worker, so
they share the imports' FileCache without locks and never overlap; the loop
only reads what the worker stores (one dict entry per finished analysis).

A document with scenes gets its faded scene hints from a second job on the
worker, once its analysis is published (matc_lsp.scenes: they cost a tenth to
a fifth of a large material's analysis), then published again.

Completion and hover never wait for the worker: they are answered from the
base, translated to the text as it is now (matc_lsp.incremental), which is
exact when the edits since the base kept the meaning.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TypeVar

from lsprotocol import types

from matc.driver import Analysis, Files
from matc.syntax.source import Source
from matc_lsp import features
from matc_lsp.heap import built_frozen
from matc_lsp.imported import ProgramFiles, publishable
from matc_lsp.incremental import Edit, Translation, same_meaning
from matc_lsp.scenes import scene_hints

T = TypeVar("T")


@dataclass(frozen=True)
class Text:
    """A document as the editor has it now."""

    uri: str
    path: str
    version: int | None
    source: Source  # its line table made once per text (matc_lsp.document)

    @property
    def text(self) -> str:
        return self.source.text


@dataclass
class Finished:
    """A finished analysis of one version, and its diagnostics once asked for.
    Stale once a file it imports (or a texture) may have changed: still an
    answer while a new one is made, no longer exact."""

    version: int | None
    analysis: Analysis
    stale: bool = False
    _published: list[types.Diagnostic] | None = None
    # the faded "not needed in scene S" hints (matc_lsp.scenes), made on the
    # worker after the analysis: its other diagnostics are published first
    hints: tuple[types.Diagnostic, ...] = ()

    def published(self, uri: str) -> list[types.Diagnostic]:
        if self._published is None:
            self._published = publishable(self.analysis, uri) + list(self.hints)
        return self._published


@dataclass(frozen=True)
class View:
    """How to answer a request on `text` from a finished analysis: the analysis
    itself (same text), through a translation (positions outside the edited
    region), or none yet (`analysis` is None: wait for one of the text)."""

    analysis: Analysis | None
    translation: Translation | None = None
    exact: bool = True


@dataclass
class Analyses:
    """The finished and wanted analyses of every open document."""

    program_files: ProgramFiles = field(default_factory=ProgramFiles)
    finished: dict[str, Finished] = field(default_factory=dict)
    _wanted: dict[str, tuple[str, concurrent.futures.Future[Finished]]] = field(
        default_factory=dict
    )
    _generation: dict[str, int] = field(default_factory=dict)  # invalidations, per uri
    _closed: set[str] = field(default_factory=set)  # closed since their last request
    # Called on the worker when a finished analysis gains its scene hints (uri,
    # version): the server publishes that version's diagnostics again.
    on_hints: Callable[[str, int | None], None] | None = None
    _worker: concurrent.futures.ThreadPoolExecutor = field(
        default_factory=lambda: concurrent.futures.ThreadPoolExecutor(
            max_workers=1, thread_name_prefix="matc-analysis"
        )
    )

    def current(self, document: Text) -> Finished | None:
        """The finished analysis of exactly this text, if there is one."""
        done = self.finished.get(document.uri)
        if done is None or done.stale or done.analysis.source.text != document.text:
            return None
        return done

    def request(self, document: Text, files: Files) -> concurrent.futures.Future[Finished]:
        """An analysis of `document` on the worker: the one already wanted for this
        text, or a new one (cancelling a wanted one of an older text not begun)."""
        wanted = self._wanted.get(document.uri)
        if wanted is not None and wanted[0] == document.text and not wanted[1].cancelled():
            return wanted[1]
        if wanted is not None:
            wanted[1].cancel()
        self._closed.discard(document.uri)
        generation = self._generation.get(document.uri, 0)
        future = self._worker.submit(self._analyse, document, files, generation)
        self._wanted[document.uri] = (document.text, future)
        return future

    async def analysis(self, now: Callable[[], Text], files: Callable[[], Files]) -> Finished:
        """The analysis of the document's text as it is now (`now()`, read again
        when a newer text cancelled the analysis awaited), waiting for the worker."""
        while True:
            document = now()
            done = self.current(document)
            if done is not None:
                return done
            future = self.request(document, files())
            try:
                return await asyncio.wrap_future(future)
            except asyncio.CancelledError:
                task = asyncio.current_task()
                if task is not None and task.cancelling():
                    raise  # this request itself was cancelled
                # the analysis was: a newer text took its place; ask again

    def now(self, document: Text, files: Callable[[], Files]) -> Analysis:
        """The analysis of this text, blocking (for requests over many documents)."""
        while True:
            done = self.current(document)
            if done is not None:
                return done.analysis
            try:
                return self.request(document, files()).result().analysis
            except concurrent.futures.CancelledError:
                continue

    def on_worker(self, work: Callable[[], T]) -> T:
        """`work()` on the worker, blocking: an analysis of a file that is not
        open still shares the imports' cache, which only the worker touches."""
        return self._worker.submit(work).result()

    def _analyse(self, document: Text, files: Files, generation: int) -> Finished:
        """On the worker: analyse, then make it the document's base unless a newer
        version finished first (a save re-analyses the same version). Stale at
        once if the document was invalidated meanwhile (it may have read the
        imports as they were)."""
        analysis = built_frozen(lambda: features.analysis_of(document.path, document.text, files))
        analysis.source.line_starts()  # split here, not in the first request that reads it
        self.program_files.analysed(document.uri, analysis)
        stale = self._generation.get(document.uri, 0) != generation
        done = Finished(document.version, analysis, stale)
        older = self.finished.get(document.uri)
        if document.uri in self._closed:
            pass  # closed meanwhile: nothing of it is kept
        elif older is None or not _newer(older.version, document.version):
            self.finished[document.uri] = done
            if analysis.scenes and any(m is not None for m in analysis.typed):
                self._worker.submit(self._hints, document.uri, done)
        return done

    def _hints(self, uri: str, done: Finished) -> None:
        """On the worker, after the analysis (whose diagnostics go out first):
        its scene hints, unless a newer analysis replaced it meanwhile; then
        `on_hints` tells the loop to publish again."""
        if self.finished.get(uri) is not done:
            return
        analysis = done.analysis
        hints = scene_hints(analysis.sources, analysis.typed, analysis.scenes, uri)
        if hints:
            done.hints, done._published = tuple(hints), None
            if self.on_hints is not None:
                self.on_hints(uri, done.version)

    def view(self, document: Text) -> View:
        """How to answer a request on `document` now."""
        return view_of(self.finished.get(document.uri), document.source)

    def diagnostics(self, document: Text) -> list[types.Diagnostic] | None:
        """The document's diagnostics without analysing, when the base's hold
        (the same text, or edits that kept the meaning); else None."""
        done = self.finished.get(document.uri)
        return None if done is None else diagnostics_of(done, self.view(document), document.uri)

    def invalidate(self, uri: str) -> None:
        """What the document imports (or a texture) may have changed: its base
        answers until a new analysis, but is no longer exact."""
        self._generation[uri] = self._generation.get(uri, 0) + 1
        self._wanted.pop(uri, None)  # one running finishes stale; a new one is asked for
        done = self.finished.get(uri)
        if done is not None:
            done.stale = True

    def forget(self, uri: str) -> None:
        """A closed document: nothing of it is kept, its analysis not begun is not made."""
        wanted = self._wanted.get(uri)
        if wanted is not None:
            wanted[1].cancel()
        self.invalidate(uri)
        self.finished.pop(uri, None)
        self._closed.add(uri)


def view_of(done: Finished | None, source: Source) -> View:
    """How a finished analysis answers for the text `source`."""
    if done is None:
        return View(None)
    base = done.analysis
    if base.source.text == source.text:
        return View(base, None, not done.stale)
    translation = Translation.between(base.source, source)
    edit = translation.edit
    exact = (
        not done.stale
        and not _in_node(base, edit)
        and same_meaning(base.source.text, source.text, edit)
    )
    return View(base, translation, exact)


def _in_node(analysis: Analysis, edit: Edit) -> bool:
    """Whether the edit touches a custom node's definition: hovers and completions
    quote its ports and body as written, spaces and comments included."""
    return any(
        n.span.start <= edit.old_end and edit.start <= n.span.end for n in analysis.tree.nodes
    )


def diagnostics_of(done: Finished, view: View, uri: str) -> list[types.Diagnostic] | None:
    """The diagnostics of the text `view` is of, when `done`'s hold for it."""
    if not view.exact:
        return None
    published = done.published(uri)
    return published if view.translation is None else view.translation.diagnostics(published, uri)


@dataclass(frozen=True)
class Plan:
    """What answers a request at once: a feature called on `analysis` at
    `position`, its result moved by `translation` (None: already in place);
    `exact` when that is what a fresh analysis of the text would answer."""

    analysis: Analysis
    position: types.Position
    translation: Translation | None = None
    exact: bool = True


def plan(view: View, source: Source, position: types.Position) -> Plan | None:
    """How to answer a request at `position` of the text `source` without waiting:
    from the finished analysis, at the position translated to its text (exact
    when the edits since kept the meaning); inside the edited region, from the
    finished analysis read with the new text (the place being typed: not exact).
    None only when no analysis has finished yet."""
    if view.analysis is None:
        return None
    if view.translation is None:
        return Plan(view.analysis, position, None, view.exact)
    old = view.translation.to_old(position)
    if old is not None:
        return Plan(view.analysis, old, view.translation, view.exact)
    return Plan(replace(view.analysis, source=source), position, None, False)


def _newer(version: int | None, than: int | None) -> bool:
    return version is not None and than is not None and version > than
