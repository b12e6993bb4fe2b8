"""matc_lsp.background.Analyses without a server: one worker, newer texts
supersede queued analyses, a closed document keeps nothing, an invalidated one
answers stale until analysed again."""

from __future__ import annotations

import threading

from conftest import EXAMPLES

from matc.driver import Files
from matc.syntax.source import Source
from matc_lsp.background import Analyses, Text

SMALL = "material A { x = 1\n output { color = x } }\n"


def _text(name: str, version: int, text: str) -> Text:
    path = str(EXAMPLES / name)
    return Text((EXAMPLES / name).as_uri(), path, version, Source(path, text))


def _blocked(analyses: Analyses) -> threading.Event:
    """Keeps the worker busy until the event is set."""
    release = threading.Event()
    analyses._worker.submit(release.wait)
    return release


def test_a_newer_text_supersedes_a_queued_analysis() -> None:
    analyses = Analyses()
    release = _blocked(analyses)
    first = analyses.request(_text("w.mat", 1, SMALL), Files())
    second = analyses.request(_text("w.mat", 2, SMALL + "// more\n"), Files())
    release.set()
    done = second.result(timeout=30)
    assert first.cancelled() and done.version == 2
    assert analyses.finished[done_uri("w.mat")] is done


def test_a_closed_document_keeps_nothing() -> None:
    analyses = Analyses()
    release = _blocked(analyses)
    queued = analyses.request(_text("closed.mat", 1, SMALL), Files())
    analyses.forget(done_uri("closed.mat"))
    release.set()
    analyses.on_worker(lambda: None)  # everything queued before has run
    assert queued.cancelled() and done_uri("closed.mat") not in analyses.finished


def test_an_invalidated_analysis_answers_but_is_not_exact() -> None:
    analyses = Analyses()
    document = _text("stale.mat", 1, SMALL)
    analyses.request(document, Files()).result(timeout=30)
    assert analyses.current(document) is not None and analyses.view(document).exact
    analyses.invalidate(document.uri)
    view = analyses.view(document)
    assert analyses.current(document) is None and view.analysis is not None and not view.exact
    fresh = analyses.request(document, Files()).result(timeout=30)
    assert analyses.current(document) is fresh and not fresh.stale


def done_uri(name: str) -> str:
    return (EXAMPLES / name).as_uri()
