"""Helpers shared by the test modules."""

from __future__ import annotations

import signal

import pytest


@pytest.fixture
def interrupt_at(monkeypatch):
    """``interrupt_at(t_s)``: the runs started after it stop as by SIGINT at their first sample at or
    after ``t_s`` (a clean stop that writes a checkpoint); ``monkeypatch.undo()`` lifts it."""
    from beltdrive import simulation

    orig = simulation._Run.monitor

    def arm(t_s: float) -> None:
        def monitor(self, k, t, y):
            if t >= t_s - 1e-12:
                self.stop.signum = signal.SIGINT
            return orig(self, k, t, y)

        monkeypatch.setattr(simulation._Run, "monitor", monitor)

    return arm
