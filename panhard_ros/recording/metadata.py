"""
The metadata records of a panhard_ros recording: their names and keys, for writer and reader.

A recording holds one parameters record at its start and one more at every change, and one event
record per reset, pause or resume, each in its place among the messages. MCAP metadata values are
strings: numbers are written as decimal text, mappings as YAML.
"""

# The node's parameters (at start and at every change).
PARAMETERS_RECORD = 'panhard_ros/parameters'
NODE = 'node'                        # the node's fully qualified name
TIME_NS = 'time_ns'                  # its clock reading, ns
LOG_TIMES_KEY = 'log_times'          # what the messages' log times are (LOG_TIMES below)
PARAMETERS_YAML = 'parameters_yaml'  # every parameter, name -> value
TOPICS_YAML = 'topics_yaml'          # the node's topics as resolved, key -> name

# A reset, pause or resume of the session.
EVENT_RECORD = 'panhard_ros/event'
EVENT_KIND = 'kind'                  # EVENT_KINDS
EVENT_KINDS = ('reset', 'pause', 'resume')
CLOCK_NS = 'clock_ns'
SIMULATION_TIME_NS = 'simulation_time_ns'

# `log_times` when each input is logged at the clock reading the session accepted it at and each
# tick's outputs at the tick's reading: what a replay as run needs.
LOG_TIMES = 'session clock'
