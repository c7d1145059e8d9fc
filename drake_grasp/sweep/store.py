"""A sweep's results on disk: ``trials.jsonl``, one strict JSON object a line, appended as
each trial finishes, so an interrupted sweep resumes where it stopped. A trial that timed
out or failed in error is run again on resuming, and its new record is appended: the last
record of a key is the trial's."""

import json
from pathlib import Path
from typing import Any

from ..result import strict


def final(record: dict[str, Any]) -> bool:
    """Whether a trial's record stands: not one that timed out or failed in error (a
    worker that died, a bug), which depend on the machine or the code, not the trial."""
    return record["outcome"] != "error" and record.get("reason") != "timed out"


class TrialStore:
    """The records of a sweep's finished trials, in ``folder / "trials.jsonl"``."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.path = self.folder / "trials.jsonl"

    def records(self) -> list[dict[str, Any]]:
        """Every record written so far, in the order written (a last line cut short by
        an interruption is left out: that trial runs again)."""
        if not self.path.is_file():
            return []
        records = []
        for line in self.path.read_text().splitlines():
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError:
                continue
        return records

    def latest(self) -> dict[str, dict[str, Any]]:
        """The last record of each trial, by key (a trial run again has two)."""
        return {record["key"]: record for record in self.records()}

    def done(self) -> set[str]:
        """The keys of the trials whose last record stands (:func:`final`): the ones a
        resumed sweep does not run again."""
        return {key for key, record in self.latest().items() if final(record)}

    def append(self, record: dict[str, Any]) -> None:
        """Write one record as a line, at once."""
        self.folder.mkdir(parents=True, exist_ok=True)
        line = json.dumps(strict(record), allow_nan=False, sort_keys=True)
        with open(self.path, "ab+") as file:
            if file.seek(0, 2):               # writes go to the end ("a")
                file.seek(-1, 2)
                if file.read(1) != b"\n":
                    file.write(b"\n")        # after a line an interruption cut short
            file.write(line.encode() + b"\n")
            file.flush()


__all__ = ["TrialStore", "final"]
