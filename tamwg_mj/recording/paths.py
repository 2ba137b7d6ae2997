"""Entity paths of the recording: one place, shared by the logger, the blueprint and tests."""

from __future__ import annotations

CAMERA = "camera"                     # camera/<name>: EncodedImage (JPEG)
MAZE = "maze"                         # the top-down view (y flipped: rerun's 2-D y points down)
WALLS = "maze/walls"
POSTS = "maze/posts"
FOOD = "maze/food"
PATH = "maze/path"                    # this trial's true trajectory, growing
PAST_PATHS = "maze/past_paths"        # the phase's earlier trials, faded
ROBOT = "maze/robot"                  # true pose as an arrow
ODOMETRY = "maze/odometry"            # the rat's own pose estimate as an arrow
GRAPH = "world_graph"                 # GraphNodes + GraphEdges
SCHEMAS = "schemas"                   # schemas/<key>: 80-cell BarCharts
BAR_KEYS = ("aPS", "RE_TAM", "RE_WG", "I")
SERIES = "series"
SIGNALS = "series/signals"            # one Scalars entity, a series per SIGNAL_KEYS entry
SIGNAL_KEYS = ("drive", "reward", "reinforcement", "delta_tam", "delta_wg")
EXPECTATIONS = "series/wg_expectations"   # a series per direction
EVENTS = "events"                     # TextLog of phases and trials

DECISION_TIMELINE = "decision"        # sequence: decisions over the whole run
SIM_TIMELINE = "sim_time"             # duration, seconds of simulated time
