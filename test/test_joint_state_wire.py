"""joint_state_wire against rclpy's own serializer: the bytes it writes deserialize to the same JointState,
and what rclpy serializes it reads back the same, for every shape a publisher may send."""
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from nao_sim_node.joint_state_wire import ARRAYS, JointStateReader, JointStateWriter, WireFormatError
from nao_sim_node.joints import JOINT_NAMES

SHAPES = [ARRAYS, ("position", "effort"), ("position",), ("velocity",), ()]
STAMP_NS = 12_345_678_901


def _message(names, arrays, values, frame_id):
    msg = JointState(name=list(names))
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(STAMP_NS, 1_000_000_000)
    for field, value in zip(arrays, values):
        setattr(msg, field, value.tolist())
    return msg


@pytest.mark.parametrize("arrays", SHAPES)
@pytest.mark.parametrize("frame_id", ["", "x", "torso_frame"])
@pytest.mark.parametrize("names", [JOINT_NAMES, JOINT_NAMES[:3], ("a", "bc", "déf")])
def test_writer_and_reader_agree_with_rclpy(arrays, frame_id, names):
    rng = np.random.default_rng(len(names) + len(frame_id))
    values = [rng.normal(size=len(names)) for _ in arrays]
    written = JointStateWriter(names, arrays, frame_id).pack(STAMP_NS, *values)

    msg = deserialize_message(written, JointState)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == divmod(STAMP_NS, 1_000_000_000)
    assert msg.header.frame_id == frame_id and tuple(msg.name) == tuple(names)
    for field in ARRAYS:
        expected = values[arrays.index(field)] if field in arrays else []
        assert np.array_equal(getattr(msg, field), expected), field

    reader = JointStateReader()
    for data in (written, serialize_message(_message(names, arrays, values, frame_id)), written):
        sample = reader.read(data)
        assert sample.stamp_ns == STAMP_NS and sample.frame_id == frame_id and sample.name == tuple(names)
        for field in ARRAYS:
            expected = values[arrays.index(field)] if field in arrays else np.zeros(0)
            assert np.array_equal(getattr(sample, field), expected), field


def test_a_repeated_name_block_is_reused_and_a_changed_one_is_decoded():
    reader = JointStateReader()
    first = reader.read(JointStateWriter(("a", "b")).pack(1, [1, 2], [3, 4], [5, 6]))
    again = reader.read(JointStateWriter(("a", "b")).pack(2, [1, 2], [3, 4], [5, 6]))
    assert again.name is first.name
    assert reader.read(JointStateWriter(("a", "c")).pack(3, [1, 2], [3, 4], [5, 6])).name == ("a", "c")
    # Same name bytes at another offset (a longer frame id shifts them): decoded afresh, still right.
    assert reader.read(JointStateWriter(("a", "b"), frame_id="abcdef").pack(4, [1, 2], [3, 4], [5, 6])).name == ("a", "b")


def test_the_writer_rewrites_only_stamp_and_values():
    writer = JointStateWriter(("a", "b"), ("position",))
    one, two = writer.pack(7, [0.5, 1.5]), writer.pack(2_000_000_009, [-1.0, 2.0])
    assert len(one) == len(two)
    msg = deserialize_message(one, JointState)
    assert list(msg.position) == [0.5, 1.5] and msg.header.stamp.nanosec == 7
    with pytest.raises(ValueError, match="0 arrays given, 1 expected"):
        writer.pack(0)
    with pytest.raises(ValueError):
        writer.pack(0, [1.0, 2.0, 3.0])      # one value per joint
    with pytest.raises(ValueError, match="arrays: unknown"):
        JointStateWriter(("a",), ("positions",))


@pytest.mark.parametrize("data, why", [
    (b"\x00\x00\x00\x00" + bytes(40), "not plain CDR little endian"),    # big endian
    (b"\x00\x07\x00\x00" + bytes(40), "not plain CDR little endian"),    # XCDR2
    (JointStateWriter(("a", "b")).pack(1, [1, 2], [3, 4], [5, 6])[:30], "JointState|fit|NUL"),
])
def test_what_it_cannot_read_raises_a_wire_format_error(data, why):
    with pytest.raises(WireFormatError, match=why):
        JointStateReader().read(data)
