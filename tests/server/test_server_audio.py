"""The console's audio event: spectrum and drill class from the microphones, a few per second,
only while someone listens; no raw audio on the wire."""

from __future__ import annotations

import time

from .conftest import Api


def test_audio_events_reach_a_listening_client(api: Api) -> None:
    rt = api.client.app.state.runtime  # type: ignore[attr-defined]
    assert rt.world.audio is not None
    rt.world.audio.place_drill([0.55, 0.25, 0.80]).set_band("high")
    deadline = time.monotonic() + 60.0
    audio: list[dict] = []
    with api.client.websocket_connect("/api/events", headers=api.op) as ws:
        while len(audio) < 2 and time.monotonic() < deadline:
            ev = ws.receive_json()
            if ev["type"] == "audio":
                audio.append(ev)
    assert len(audio) == 2, "no audio events within 60 s"
    d = audio[-1]["data"]
    assert len(d["spectrum_db"]) == 64 and len(d["spectrum_edges_hz"]) == 65
    assert d["band"] == "high" and d["margin"] > 0
    assert set(d) == {"t", "band", "margin", "level_dbfs", "spectrum_db", "spectrum_edges_hz"}
    assert audio[1]["t"] > audio[0]["t"]
