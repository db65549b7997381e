"""Start of a recorded run: the plant holds t = 0 until the recorder says its streams matched.

Two real node processes over DDS: a realtime plant with ``start_when_recorder_ready`` and, started
later, a recorder of truth/state. The plant must neither advance nor lose the first samples of the
run to the late recorder.
"""

import time

from mcap.reader import make_reader

from conftest import wait_for
from ghv_ros.recording import loss


def test_plant_holds_t0_until_the_recorder_is_ready(ros_env, node_processes, tmp_path):
    plant = node_processes(["plant", "--ros-args", "-p", "graph.clock_mode:=realtime", "-p", "start_delay_s:=0.0",
                            "-p", "duration_s:=1.0", "-p", "stall_warning_s:=1.0",
                            "-p", "start_when_recorder_ready:=true"], ros_env, "plant")
    # No recorder yet: t = 0 is held and the plant says what it waits for.
    wait_for(lambda: "waiting for the recorder's announcement" in plant.output(), 60.0,
             what="plant's warning that it waits for the recorder")
    assert plant.proc.poll() is None, plant.output()          # still holding, not run to the end
    out = tmp_path / "gate.mcap"
    rec = node_processes(["recorder", "--ros-args", "-p", f"output:={out}", "-p", "graph.clock_mode:=realtime",
                          "-p", "topics:=[truth/state]", "-p", "expected_publishers:=[plant]"],
                         ros_env, "recorder")
    wait_for(lambda: plant.proc.poll() is not None, 60.0, what="plant to run its 1 s once the recorder is ready")
    assert plant.proc.returncode == 0, plant.output()
    assert "recorder ready" in plant.output()
    assert "ready after" in rec.output()
    time.sleep(0.5)
    assert rec.interrupt() == 0, rec.output()
    with open(out, "rb") as f:
        reader = make_reader(f)
        records = {r.name: dict(r.metadata) for r in reader.iter_metadata()}
    with open(out, "rb") as f:
        stamps = [m.log_time for _, _, m in make_reader(f).iter_messages(topics=["/truth/state"])]
    report = loss.from_metadata(records[loss.METADATA_NAME])
    state = report.topics["/truth/state"]
    # The run from t = 0 on is in the file. (Realtime: while t = 0 is held only /clock goes out;
    # with no velocity stage here, the warm-up ends after its wait and the plant paces on.)
    # truth/state is best effort in realtime: under load a few samples may drop, so the test asks
    # for the start of the run (not one exact sample) and nearly all of it.
    advanced = sorted(s for s in stamps if s > 0)
    assert advanced and advanced[0] <= 30_000_000 and advanced[-1] <= 1_000_000_000, (advanced[:3], advanced[-3:])
    assert advanced == sorted(set(advanced)) and len(advanced) >= 90, len(advanced)
    assert state.published >= state.recorded, state
