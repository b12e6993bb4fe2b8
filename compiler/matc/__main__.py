"""`python -m matc`, and the `matc` command's entry point.

Ctrl-C exits quietly with status 130 at any moment, also while the modules are
still being imported (numpy, Lark and the backends take a few tenths of a
second), which is why this entry installs its handler first and imports the
command line only inside `main`. Only the interpreter's own start-up, before
any of this runs, is out of its reach.
"""

import signal
import sys
from types import FrameType

_inside_main = False
_pressed = False


def _interrupted(signum: int, frame: FrameType | None) -> None:
    """Inside `main`, unwind as KeyboardInterrupt (temporaries are cleaned up
    and the commands that serve stop cleanly); before it, just exit. A second
    Ctrl-C kills the process."""
    global _pressed
    _pressed = True
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    if _inside_main:
        raise KeyboardInterrupt
    raise SystemExit(130)


if signal.getsignal(signal.SIGINT) is signal.default_int_handler:  # not when started ignoring it
    signal.signal(signal.SIGINT, _interrupted)


def main() -> int:
    global _inside_main
    _inside_main = True
    status: int | None = None  # None: the command did not return
    try:
        try:
            from matc.cli import main as run

            status = run()
        finally:  # the status is decided: a Ctrl-C while Python shuts down changes nothing
            signal.signal(signal.SIGINT, signal.SIG_IGN)
    except BaseException:
        # Whatever a Ctrl-C turned into, too: numpy's import, interrupted,
        # raises ImportError from the KeyboardInterrupt.
        if not _pressed:
            raise
    # A command that handled the Ctrl-C itself (`matc view` stops on it) says
    # how it ended; anything a Ctrl-C cut short is 130.
    return 130 if status is None else status


if __name__ == "__main__":
    sys.exit(main())
