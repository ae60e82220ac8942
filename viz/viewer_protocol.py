"""The few viewer-control messages the screenshot script exchanges with rerun's web viewer, in protobuf.

The web viewer's page exposes its handle (``window._handle``): ``viewer_state()`` answers a
``GetStateResponse`` and ``viewer_control(bytes)`` takes a ``ViewerControlRequest``, the messages of
rerun's ``rerun/v1alpha1/viewer_control.proto`` that ``rerun.experimental.ViewerClient`` sends to a native
viewer over gRPC. The field numbers below are those of rerun 0.41 (the pinned rerun-sdk; the protocol is
marked unstable upstream). A mismatch cannot pass unnoticed: the screenshot script reads the time cursor
back after moving it and fails when it is not where it was asked to be.
"""

from dataclasses import dataclass, field

PLAY_STATE_PAUSED = 1                         # rerun.viewer_control.v1alpha1.PlayState
SET_TIME_CURSOR = 6                           # ViewerControlRequest.kind
LENGTH_DELIMITED, VARINT = 2, 0


def _varint(value):
    value &= (1 << 64) - 1                    # int64 is sent as its two's complement
    out = bytearray()
    while True:
        byte, value = value & 0x7F, value >> 7
        out.append(byte | (0x80 if value else 0))
        if not value:
            return bytes(out)


def _field(number, value):
    """One field: an int (varint) or bytes/str (length-delimited)."""
    if isinstance(value, int):
        return _varint(number << 3 | VARINT) + _varint(value)
    data = value.encode() if isinstance(value, str) else value
    return _varint(number << 3 | LENGTH_DELIMITED) + _varint(len(data)) + data


def _read_varint(data, i):
    value = shift = 0
    while True:
        byte = data[i]
        i += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, i


def fields(data):
    """``{field number: [value, ...]}`` of one message: ints for varints, bytes for length-delimited fields."""
    out, i = {}, 0
    while i < len(data):
        key, i = _read_varint(data, i)
        kind = key & 7
        if kind == VARINT:
            value, i = _read_varint(data, i)
        elif kind == LENGTH_DELIMITED:
            n, i = _read_varint(data, i)
            value, i = data[i:i + n], i + n
        elif kind in (1, 5):                  # fixed 64 / 32 bit: not used by these messages, skipped
            value, i = data[i:i + (8 if kind == 1 else 4)], i + (8 if kind == 1 else 4)
        else:
            raise ValueError(f"unsupported protobuf wire type {kind}")
        out.setdefault(key >> 3, []).append(value)
    return out


def _int64(value):
    return value - (1 << 64) if value >= 1 << 63 else value


def set_time_cursor_request(timeline, time):
    """A ``ViewerControlRequest`` moving the active recording's cursor to ``time`` on ``timeline``, paused.

    ``SetTimeCursorRequest``: timeline = 2 (``Timeline.name`` = 1), time = 3 (``TimelineTime.time`` = 1:
    a sequence index, or nanoseconds on a duration timeline), play_state = 5.
    """
    request = _field(2, _field(1, timeline)) + _field(3, _field(1, int(time))) + _field(5, PLAY_STATE_PAUSED)
    return _field(SET_TIME_CURSOR, request)


@dataclass(frozen=True)
class Recording:
    store_id: str
    timelines: dict                           # timeline name -> (start, end), the inclusive range of its data
    cursor: tuple | None                      # (timeline name, time) of the time cursor, None when unset
    play_state: int


@dataclass(frozen=True)
class ViewerState:
    active: str | None                        # store id of the active recording
    loading: tuple = ()                       # names of the sources still loading
    recordings: tuple = field(default_factory=tuple)

    @property
    def active_recording(self):
        return next((r for r in self.recordings if r.store_id == self.active), None)


def _text(values):
    return values[0].decode() if values else None


def _timeline_range(timeline):
    """``(name, (start, end) or None)`` of a ``ViewerTimeline`` (timeline = 1, time_range = 3: start 1, end 2)."""
    parts = fields(timeline)
    name = _text(fields(parts[1][0]).get(1, [])) if 1 in parts else None
    if 3 not in parts:
        return name, None
    bounds = fields(parts[3][0])
    return name, (_int64(bounds.get(1, [0])[0]), _int64(bounds.get(2, [0])[0]))


def _recording(data):
    """A ``ViewerRecording``: store_id = 1, timelines = 2, current_time = 3 (``TimeCursor``: timeline = 1,
    time = 3), play_state = 5."""
    parts = fields(data)
    timelines = dict(_timeline_range(t) for t in parts.get(2, []))
    cursor = None
    if 3 in parts:
        at = fields(parts[3][0])
        if 1 in at and 3 in at:
            cursor = (_text(fields(at[1][0]).get(1, [])), _int64(fields(at[3][0]).get(1, [0])[0]))
    return Recording(_text(parts.get(1, [])), {k: v for k, v in timelines.items() if v is not None}, cursor,
                     parts.get(5, [0])[0])


def parse_state(data):
    """The ``GetStateResponse`` bytes of ``viewer_state()``: active_store_id = 2, recordings = 3, loading = 7
    (``ViewerLoadingSource.name`` = 1)."""
    parts = fields(data)
    return ViewerState(active=_text(parts.get(2, [])),
                       loading=tuple(_text(fields(s).get(1, [])) for s in parts.get(7, [])),
                       recordings=tuple(_recording(r) for r in parts.get(3, [])))
