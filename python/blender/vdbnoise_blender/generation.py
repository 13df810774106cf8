"""A volume generation in a Python thread: the bundled module's call runs with the GIL released,
reports its progress through a callback and stops when asked (the callback returns False)."""

import threading

#: Tests (and scripts) may set a function progress_hook(percent) -> bool; False cancels the
#: running generation as Esc does in the UI.
progress_hook = None


class Generation:
    """function(progress=..., **kwargs) in a thread; percent, result and error once done."""

    def __init__(self, function, kwargs):
        self.percent = 0
        self.result = None
        self.error = None
        self._cancel = False
        self._function = function
        # The add-on's volumes are the unit cube; the object's scale gives them their size in
        # metres (the library's own default world size would be 30 m for a cloud).
        self._kwargs = dict(kwargs)
        self._kwargs.setdefault("size", 1.0)
        self._thread = threading.Thread(target=self._run, name="vdbnoise", daemon=True)

    def start(self):
        self._thread.start()
        return self

    def cancel(self):
        """Asks the run to stop at its next progress report."""
        self._cancel = True

    def running(self):
        return self._thread.is_alive()

    def wait(self, seconds):
        self._thread.join(seconds)

    def cancelled(self):
        from . import vdbnoise
        return isinstance(self.error, vdbnoise.Cancelled)

    def _progress(self, percent):
        # Called from the module's worker threads (GIL held): no bpy here.
        self.percent = percent
        if progress_hook is not None and progress_hook(percent) is False:
            self._cancel = True
        return not self._cancel

    def _run(self):
        try:
            self.result = self._function(progress=self._progress, **self._kwargs)
        except BaseException as error:  # Cancelled is a KeyboardInterrupt
            self.error = error
