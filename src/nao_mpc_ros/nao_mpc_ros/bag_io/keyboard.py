"""A space bar watcher on the controlling terminal, for pausing playback."""

from __future__ import annotations

import os
import select
import sys
import threading
from collections.abc import Callable


class SpaceBarToggle:
    """Calls ``on_toggle`` on every space key press while stdin is a terminal."""

    def __init__(self, on_toggle: Callable[[], None]):
        self._on_toggle = on_toggle
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.active = sys.stdin.isatty()
        if self.active:
            self._thread = threading.Thread(target=self._run, daemon=True)
            self._thread.start()

    def _run(self) -> None:
        import termios
        import tty

        fd = sys.stdin.fileno()
        saved = termios.tcgetattr(fd)
        try:
            tty.setcbreak(fd)
            while not self._stop.is_set():
                ready, _, _ = select.select([fd], [], [], 0.1)
                if ready and os.read(fd, 1) == b" ":
                    self._on_toggle()
        finally:
            termios.tcsetattr(fd, termios.TCSADRAIN, saved)

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
