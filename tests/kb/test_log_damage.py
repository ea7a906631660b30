"""The RocksDB log framing check that refuses to resume a damaged KB (bt_robot.kb.store.log_damage)."""

import struct

from bt_robot.kb.store import WAL_BLOCK, log_damage


def _record(payload: bytes, kind: int = 1) -> bytes:
    return struct.pack("<IHB", 0x5A5A5A5A, len(payload), kind) + payload


def test_a_block_padded_with_up_to_ten_zeros_is_whole(tmp_path):
    for trailer in (7, 8, 10):  # a record ends this many bytes before its block's end
        first = _record(b"x" * (WAL_BLOCK - 7 - trailer))
        path = tmp_path / f"{trailer}.log"
        path.write_bytes(first + b"\0" * trailer + _record(b"next block"))
        assert log_damage(path) is None, trailer  # seen in a real run's WAL: 7 zeros before a block's end


def test_a_cut_short_or_scrambled_log_is_damaged(tmp_path):
    whole = _record(b"a" * 100) + _record(b"b" * 50)
    cut = tmp_path / "cut.log"
    cut.write_bytes(whole[:-10])
    assert "cut short" in log_damage(cut)
    bad = tmp_path / "bad.log"
    bad.write_bytes(_record(b"a" * 100) + _record(b"c" * 20, kind=3))  # a LAST fragment with no FIRST
    assert "out of place" in log_damage(bad)
    zeros_then_data = tmp_path / "hole.log"  # zeros mid-block, then more records: not padding
    zeros_then_data.write_bytes(_record(b"a" * 100) + b"\0" * 20 + _record(b"d" * 30))
    assert log_damage(zeros_then_data) is not None
    ok = tmp_path / "ok.log"
    ok.write_bytes(whole + b"\0" * 64)  # space allocated ahead, never written
    assert log_damage(ok) is None
