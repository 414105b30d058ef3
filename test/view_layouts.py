"""
The shipped Foxglove and PlotJuggler layouts, read as their tools read them, against a recording.

Each layout's series must name a topic of the recording and a field its messages have, in the
tool's own path syntax: Foxglove message paths (`/topic.field.sub[index]`) and PlotJuggler
series names, as its ROS parser makes them (`/topic/field/sub`; a JointState's
`/topic/<name>/position`; a DiagnosticArray's `/topic/<hardware_id>/<status name>/<key>`).
A path of any other form fails: nothing is skipped.
"""

import json
from pathlib import Path
import re
import xml.etree.ElementTree as ElementTree

from mcap_ros2.reader import read_ros2_messages

VIEWS = Path(__file__).resolve().parents[1] / 'views'
FOXGLOVE = VIEWS / 'panhard_ros.foxglove.json'
PLOTJUGGLER = VIEWS / 'panhard_ros.plotjuggler.xml'


def last_messages(path):
    """Return the last decoded message of each topic of an MCAP recording."""
    last = {}
    for item in read_ros2_messages(str(path)):
        last[item.channel.topic] = item.ros_msg
    return last


def _split_topic(path, topics, separator):
    """Split `path` into (the longest recorded topic it starts with, the rest)."""
    best = max((t for t in topics if path == t or path.startswith(t + separator)), key=len,
               default=None)
    assert best is not None, f'{path}: no recorded topic starts it (topics: {sorted(topics)})'
    return best, path[len(best) + len(separator):]


def foxglove_paths():
    """Return (topic or message path, label) of every series and topic the layout names."""
    config = json.loads(FOXGLOVE.read_text())['configById']
    found = []
    for panel_id, panel in config.items():
        for series in panel.get('paths', []):
            found.append((series['value'], series.get('label', '')))
        for topic in panel.get('topics', {}):
            found.append((topic, ''))
        for layer in panel.get('layers', {}).values():
            if layer.get('sourceType') == 'topic':
                found.append((layer['topic'], ''))
        if 'topicToRender' in panel:
            found.append((panel['topicToRender'], ''))
    return found


def check_foxglove(last):
    """Assert that every Foxglove path resolves to a number on the recorded messages."""
    checked = 0
    for path, label in foxglove_paths():
        topic, rest = _split_topic(path, last, '.')
        value = last[topic]
        for part in filter(None, rest.split('.')):
            match = re.fullmatch(r'([a-z_]+)(?:\[(\d+)\])?', part)
            assert match, f'{path}: {part!r} is not a field or an indexed field'
            value = getattr(value, match.group(1))
            if match.group(2) is not None:
                index = int(match.group(2))
                names = getattr(last[topic], 'name', None)
                if isinstance(names, list) and names:
                    # A JointState's arrays are parallel to its names: the label says which.
                    assert names[index] in label, f'{path}: index {index} is {names[index]}'
                value = value[index]
        if rest:
            assert isinstance(value, (int, float)), f'{path}: {value!r} is not a number'
        checked += 1
    return checked


def plotjuggler_series():
    """Return the curve names of the PlotJuggler layout and the topics it subscribes to."""
    root = ElementTree.parse(PLOTJUGGLER).getroot()
    curves = [c.get('name') for c in root.iter('curve')]
    selected = root.find(".//plugin[@ID='ROS2 Topic Subscriber']/selected_topics")
    return curves, selected.get('value').split(';')


def check_plotjuggler(last):
    """Assert that every PlotJuggler curve is a series its ROS parser makes of the recording."""
    curves, topics = plotjuggler_series()
    for topic in topics:
        assert topic in last, f'{topic}: subscribed by the PlotJuggler layout, not recorded'
    for curve in curves:
        topic, rest = _split_topic(curve, last, '/')
        msg = last[topic]
        kind = type(msg).__name__
        if kind == 'JointState':
            name, field = rest.rsplit('/', 1)
            assert name in msg.name, f'{curve}: no joint {name!r} in {list(msg.name)}'
            assert len(getattr(msg, field)) == len(msg.name), f'{curve}: {field} is empty'
        elif kind == 'DiagnosticArray':
            series = {f'{s.hardware_id}/{s.name}/{kv.key}': kv.value for s in msg.status
                      for kv in s.values}
            assert rest in series, f'{curve}: not among {sorted(series)}'
            float(series[rest])   # PlotJuggler plots a value that reads as a number
        else:
            value = msg
            for part in rest.split('/'):
                value = getattr(value, part)
            assert isinstance(value, (int, float)), f'{curve}: {value!r} is not a number'
    return len(curves)
