"""
Best-effort samples a subscriber in another process loses when publishing starts on the match.

Each trial starts a subscriber process (sensor-data QoS, deep queue), then a publisher process
that waits until `get_subscription_count()` reports the subscriber, sleeps the settle time and
publishes 200 numbered samples 1 ms apart. The subscriber reports the first number it received:
DDS matches the two sides separately, and what the publisher sends before the subscriber has
matched it is dropped. This is why excitation_node waits `match_settle_s` after the match. Run it
with and without a CPU load beside it; each trial uses its own ROS_DOMAIN_ID.

    .venv/bin/python bench/probe_match_race.py [--trials 16] [--settle 0 0.02 0.25]
"""

import argparse
import collections
import os
import subprocess
import sys
import time

SUBSCRIBER = r"""
import sys, time, rclpy
from rclpy.qos import HistoryPolicy, qos_profile_sensor_data, QoSProfile
from std_msgs.msg import UInt32
rclpy.init()
node = rclpy.create_node('probe_subscriber')
qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                 reliability=qos_profile_sensor_data.reliability,
                 durability=qos_profile_sensor_data.durability)
got = []
node.create_subscription(UInt32, 'probe', lambda m: got.append(m.data), qos)
print('ready', flush=True)
end = time.monotonic() + float(sys.argv[1])
while time.monotonic() < end and len(got) < 200:
    rclpy.spin_once(node, timeout_sec=0.01)
print(got[0] if got else -1, len(got), flush=True)
"""

PUBLISHER = r"""
import sys, time, rclpy
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import UInt32
rclpy.init()
node = rclpy.create_node('probe_publisher')
pub = node.create_publisher(UInt32, 'probe', qos_profile_sensor_data)
while pub.get_subscription_count() == 0:
    time.sleep(0.0005)
time.sleep(float(sys.argv[1]))
for i in range(200):
    pub.publish(UInt32(data=i))
    time.sleep(0.001)
"""


def trial(settle_s, domain_id):
    """Return (first sample received, samples received) of one subscriber/publisher pair."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    sub = subprocess.Popen([sys.executable, '-c', SUBSCRIBER, '8'], env=env,
                           stdout=subprocess.PIPE, text=True)
    assert sub.stdout.readline().strip() == 'ready'
    time.sleep(0.3)
    subprocess.run([sys.executable, '-c', PUBLISHER, repr(settle_s)], env=env, timeout=20,
                   check=True)
    first, count = (int(v) for v in sub.communicate(timeout=20)[0].split())
    return first, count


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--trials', type=int, default=16)
    parser.add_argument('--settle', type=float, nargs='+', default=[0.0, 0.02, 0.25],
                        help='seconds between the match and the first sample')
    args = parser.parse_args()
    for settle_s in args.settle:
        firsts = collections.Counter()
        for k in range(args.trials):
            first, _ = trial(settle_s, 150 + k % 50)
            firsts[first] += 1
        lost = sum(n for first, n in firsts.items() if first != 0)
        line = f'settle {settle_s:g} s: first samples lost in {lost} of {args.trials} trials'
        if lost:
            worst = max((first for first in firsts if first > 0), default=0)
            line += f' (at most {worst} samples, 1 ms apart; {firsts[-1]} received none)'
        print(line)


if __name__ == '__main__':
    main()
