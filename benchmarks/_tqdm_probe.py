"""Run ``python -m seqbook ...`` while logging every tqdm progress bar to a JSON-lines file.

``python benchmarks/_tqdm_probe.py LOG reproduce NAME --scale paper --json`` runs the CLI with
``tqdm.auto.tqdm`` (what seqbook's experiments and sweeps use) replaced by a subclass that appends
``{"ev": "open"|"update"|"close", "bar": id, "desc", "n", "total", "t"}`` lines to ``LOG``
(updates at most every 0.5 s per bar). ``paper_scale.py`` reads the log to project the time of a
run it had to stop: a bar that reached ``n`` of ``total`` after ``s`` seconds needs about
``s * total / n`` in all.
"""

from __future__ import annotations

import json
import sys
import time


def _install(log_path: str) -> None:
    import tqdm
    import tqdm.auto
    import tqdm.std

    fh = open(log_path, "a", buffering=1)  # noqa: SIM115 - open for the life of the process
    t_start = time.monotonic()

    def log(**kw):
        kw["t"] = round(time.monotonic() - t_start, 3)
        fh.write(json.dumps(kw) + "\n")

    class ProbeTqdm(tqdm.std.tqdm):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self._probe_last = -1.0
            log(ev="open", bar=id(self), desc=self.desc, n=self.n, total=self.total)

        def update(self, n=1):
            out = super().update(n)
            now = time.monotonic()
            if now - self._probe_last >= 0.5 or (self.total and self.n >= self.total):
                self._probe_last = now
                log(ev="update", bar=id(self), desc=self.desc, n=self.n, total=self.total)
            return out

        def close(self):
            if not getattr(self, "_probe_closed", False):
                self._probe_closed = True
                log(ev="close", bar=id(self), desc=self.desc, n=self.n, total=self.total)
            return super().close()

    tqdm.auto.tqdm = ProbeTqdm
    tqdm.tqdm = ProbeTqdm
    tqdm.std.tqdm = ProbeTqdm


if __name__ == "__main__":
    _install(sys.argv[1])
    from seqbook.cli import main

    raise SystemExit(main(sys.argv[2:]))
