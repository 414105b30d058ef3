"""sim_node's recorder: a write asked on another thread waits for the stepping thread's."""

import logging
import threading

from diagnostic_msgs.msg import DiagnosticArray
from mcap.reader import make_reader
from nav_msgs.msg import Odometry
from panhard_ros.recording.writer import qos_yaml
from panhard_ros.ros.session_recorder import SessionRecorder
from rclpy.serialization import serialize_message


def test_writes_asked_on_the_main_thread_go_in_order_on_the_writer_thread(tmp_path):
    settings = {'recording.path': str(tmp_path), 'recording.split_size_mb': 0.0,
                'recording.split_duration_s': 0.0, 'recording.compression': 'none',
                'recording.flush_period_s': 0.5}
    reliable = qos_yaml(reliable=True, depth=10)
    recorder = SessionRecorder(settings, [('diagnostics', '/diagnostics', DiagnosticArray,
                                           reliable),
                                          ('sprung_odom', '/sprung/odometry', Odometry, reliable)],
                               logging.getLogger(__name__))
    diagnostics, odometry = serialize_message(DiagnosticArray()), serialize_message(Odometry())
    go, done = threading.Event(), threading.Event()

    def stepping():
        go.wait()
        recorder.published('sprung_odom', odometry, 2)
        done.set()

    thread = threading.Thread(target=stepping)
    recorder.write_from(thread)
    thread.start()
    recorder.published('diagnostics', diagnostics, 1)   # the main thread's: it waits
    assert recorder.summary().endswith('(0 messages)')
    go.set()
    assert done.wait(10.0)
    thread.join()
    assert recorder.summary().endswith('(2 messages)')
    recorder.published('diagnostics', diagnostics, 3)   # the writer is gone: written at once
    recorder.published('diagnostics', diagnostics, 4)
    recorder.close()
    (path,) = tmp_path.glob('*.mcap')
    with open(path, 'rb') as f:
        order = [(channel.topic, message.log_time)
                 for _, channel, message in make_reader(f).iter_messages(log_time_order=False)]
    assert order == [('/diagnostics', 1), ('/sprung/odometry', 2), ('/diagnostics', 3),
                     ('/diagnostics', 4)]
