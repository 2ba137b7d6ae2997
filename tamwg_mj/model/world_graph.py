"""WorldGraphL: the topological map and its reinforcement learning [paper 2.2, 3.15].

Nodes are created on demand from PlaceCellL patterns. Each node keeps up to eight patterns,
one per direction the rat faced there. At each step the current pattern is compared with the
stored patterns of the same direction (min-overlap similarity):
- similar to one node: that node is activated and stores the most recent pattern;
- strongly similar to several nodes (each above ``merge_similarity``): they stand for one
  place and are merged into the oldest; otherwise the most similar node wins;
- similar to none: if the affordance state changed, a new node is created; if it did not, the
  rat is still at the current node, which stores the pattern for this direction.
Only nodes the rat has been at near where it is now (``recognition_radius``, by path
integration: its odometry) are candidates: two corridors with the same affordances facing the
same way (a plus maze's south and north arms) are two places, not one.
Moving from node a to node b creates the arc a -> b with the direction moved and the number of
steps taken. Learning: a general actor-critic over the place cells, and a particular actor per
node whose eligibility marks the direction the rat left the node in. The expectation of an arc
is the node's weight plus the discounted best expectation ahead, over a sequence of nodes,
divided by the arc's steps.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tamwg_mj.model.fdl import similarity
from tamwg_mj.model.params import N_DIRECTIONS, WGParams
from tamwg_mj.model.world_graph_plan import plan_graph, reachable_reward

PLACE_SPACING_M = 0.05    # positions a node remembers are at least this far apart


@dataclass
class Arc:
    target: int
    steps: int
    expectation: float = 0.0


@dataclass
class Node:
    id: int
    patterns: dict[int, np.ndarray] = field(default_factory=dict)   # direction -> pattern
    weights: np.ndarray = field(default_factory=lambda: np.zeros(N_DIRECTIONS))
    traces: np.ndarray = field(default_factory=lambda: np.zeros(N_DIRECTIONS))
    # The particular actor of each further drive (thirst): its own weights, the same traces.
    drive_weights: dict[str, np.ndarray] = field(default_factory=dict)
    # The reward met on arriving here, remembered (planning): hunger's, then each further drive's.
    reward: float = 0.0
    drive_reward: dict[str, float] = field(default_factory=dict)
    arcs: dict[int, Arc] = field(default_factory=dict)                # direction -> arc
    position_sum: np.ndarray = field(default_factory=lambda: np.zeros(2))
    visits: int = 0
    # Odometric positions at which the node was active (a few cm apart at least).
    places: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    # Each stored pattern's sum, for similarity (a cache, not state): direction -> (the
    # pattern it was taken of, its sum); checked by identity, so a pattern put in by any
    # means (a merge, a load) is summed afresh.
    _totals: dict[int, tuple[np.ndarray, float]] = field(default_factory=dict, repr=False,
                                                         compare=False)

    def distance(self, xy: np.ndarray) -> float:
        """The distance from ``xy`` to the nearest place the node was active at (inf: none)."""
        if not len(self.places):
            return np.inf
        d = self.places - xy
        return float(np.hypot(d[:, 0], d[:, 1]).min())

    def near(self, xy: np.ndarray, radius: float) -> bool:
        """Was the node active within ``radius`` of ``xy``?"""
        return bool(len(self.places)) and self.distance(xy) <= radius

    def remember(self, xy: np.ndarray) -> None:
        if not len(self.places) or self.distance(xy) > PLACE_SPACING_M:
            self.places = np.vstack([self.places, xy[None, :]])

    def similarity(self, pcl: np.ndarray, direction: int) -> float:
        """Min-overlap similarity of ``pcl`` to the pattern stored for ``direction``."""
        pat = self.patterns[direction]
        kept = self._totals.get(direction)
        if kept is None or kept[0] is not pat:
            kept = self._totals[direction] = (pat, float(np.sum(pat)))
        return similarity(pcl, pat, kept[1])

    @property
    def position(self) -> tuple[float, float]:
        """Mean (odometric) position at which the node was active, for drawing the map."""
        if self.visits == 0:
            return (0.0, 0.0)
        p = self.position_sum / self.visits
        return (float(p[0]), float(p[1]))


class WorldGraphL:
    """The world graph layer."""

    def __init__(self, params: WGParams, n_place_cells: int,
                 more_drives: tuple[str, ...] = ()) -> None:
        """``more_drives``: drives besides hunger (e.g. thirst), each with an actor-critic of
        its own over the same graph: the world graph learns where each resource is
        [Guazzelli et al. 1998]; hunger's are ``critic``, ``actor`` and ``Node.weights``."""
        self.p = params
        self.more_drives = tuple(more_drives)
        self.drive_critic = {d: np.zeros(n_place_cells) for d in self.more_drives}
        self.drive_actor = {d: np.zeros((N_DIRECTIONS, n_place_cells)) for d in self.more_drives}
        self.nodes: dict[int, Node] = {}
        self.next_id = 0
        self.current: int | None = None
        self.steps_since_node = 0
        self.merges = 0
        self.critic = np.zeros(n_place_cells)
        self.actor = np.zeros((N_DIRECTIONS, n_place_cells))
        self._prev_x: np.ndarray | None = None
        self._prev_dir: int | None = None
        self.last_delta = 0.0
        self.last_similarities: list[tuple[float, int]] = []
        self._met: dict[str | None, float] = {}    # this step's reinforcement, per drive
        # Planning: the largest reward ever remembered at a place, per drive (None: hunger's),
        # the scale a plan's reward is weighed against (docs/model.md, "Planning ...").
        self.best_reward: dict[str | None, float] = {None: 0.0,
                                                     **{d: 0.0 for d in self.more_drives}}

    # --- graph ------------------------------------------------------------------------------
    def reset_trial(self) -> None:
        self.current = None
        self.steps_since_node = 0
        self._prev_x = None
        self._prev_dir = None
        for node in self.nodes.values():
            node.traces[:] = 0.0

    def _new_node(self) -> Node:
        node = Node(self.next_id,
                    drive_weights={d: np.zeros(N_DIRECTIONS) for d in self.more_drives},
                    drive_reward={d: 0.0 for d in self.more_drives})
        self.nodes[node.id] = node
        self.next_id += 1
        return node

    def _merge(self, keep: int, gone: int) -> None:
        """Merge node ``gone`` into node ``keep`` (the two stand for one place)."""
        a, b = self.nodes[keep], self.nodes.pop(gone)
        for d, pat in b.patterns.items():
            a.patterns.setdefault(d, pat)          # the older node's view wins
        np.maximum(a.weights, b.weights, out=a.weights)
        for d, w in b.drive_weights.items():
            np.maximum(a.drive_weights[d], w, out=a.drive_weights[d])
        np.maximum(a.traces, b.traces, out=a.traces)
        a.reward = max(a.reward, b.reward)
        for d, r in b.drive_reward.items():
            a.drive_reward[d] = max(a.drive_reward.get(d, 0.0), r)
        a.position_sum += b.position_sum
        a.visits += b.visits
        for xy in b.places:
            a.remember(xy)
        for d, arc in b.arcs.items():
            if d in a.arcs:
                a.arcs[d].expectation = max(a.arcs[d].expectation, arc.expectation)
            else:
                a.arcs[d] = arc
        for node in self.nodes.values():
            for arc in node.arcs.values():
                if arc.target == gone:
                    arc.target = keep
        a.arcs = {d: arc for d, arc in a.arcs.items() if arc.target != keep}
        if self.current == gone:
            self.current = keep
        self.merges += 1

    def update(self, pcl: np.ndarray, direction: int, changed: bool,
               position: tuple[float, float], afforded: frozenset[int] | None = None) -> int:
        """Recognise, create or merge the node for place pattern ``pcl`` seen facing
        ``direction``; ``changed``: the affordance state changed since the last step;
        ``afforded``: the absolute directions open here now (with planning, an arc the rat
        cannot take from here now is dropped: a block cut it)."""
        sims = []
        here = np.asarray(position, dtype=float)
        for node in self.nodes.values():
            if direction in node.patterns and node.near(here, self.p.recognition_radius):
                sims.append((node.similarity(pcl, direction), node.id))
        self.last_similarities = sorted(sims, reverse=True)
        active = [(s, nid) for s, nid in sims if s >= self.p.similarity]
        strong = [nid for s, nid in sims if s >= self.p.merge_similarity]
        if len(strong) > 1:
            keep = min(strong)
            for nid in strong:
                if nid != keep and nid in self.nodes:
                    self._merge(keep, nid)
            active = [(1.0, keep)]
        here_node = self._node_here(here) if self.p.planning and not active else None
        if active:
            node = self.nodes[max(active)[1]]
        elif here_node is not None:
            node = here_node      # planning: one place is one node, whichever way it is faced
        elif changed or self.current is None:
            node = self._new_node()
        else:
            node = self.nodes[self.current]
        node.patterns[direction] = pcl.copy()
        if self.p.planning:
            self._remember_reward(node)
            if afforded is not None:
                node.arcs = {d: arc for d, arc in node.arcs.items() if d in afforded}
        node.position_sum += here
        node.visits += 1
        node.remember(here)
        if self.current is not None and node.id != self.current and self._prev_dir is not None:
            src = self.nodes[self.current]
            arc = src.arcs.get(self._prev_dir)
            steps = max(self.steps_since_node, 1)
            if arc is None:
                src.arcs[self._prev_dir] = Arc(node.id, steps)
            else:
                if self.p.planning and arc.target != node.id:
                    self._redirect(arc.target, node.id, self._prev_dir)
                arc.target, arc.steps = node.id, steps
        if node.id != self.current:
            self.steps_since_node = 0
        self.current = node.id
        return node.id

    def _node_here(self, here: np.ndarray) -> Node | None:
        """The node that was active nearest ``here``, within ``plan_place_radius``."""
        best, best_d = None, self.p.plan_place_radius
        for node in self.nodes.values():
            if len(node.places):
                d = node.distance(here)
                if d <= best_d:
                    best, best_d = node, d
        return best

    def _redirect(self, old: int, new: int, direction: int) -> None:
        """A move that led to node ``old`` now leads to ``new`` (a block stands there, or was
        taken away): every arc that made the same move into ``old`` now leads to ``new``."""
        for other in self.nodes.values():
            arc = other.arcs.get(direction)
            if arc is not None and arc.target == old and other.id != new:
                arc.target = new      # (not the new place's own arc: no loop onto itself)

    def _remember_reward(self, node: Node) -> None:
        """The reward this step met, where it was met (only its positive part: the cost of a
        step is in the discount)."""
        a = self.p.plan_reward_rate
        for drive, r in self._met.items():
            met = max(r, 0.0)
            if drive is None:
                node.reward += a * (met - node.reward)
                kept = node.reward
            else:
                node.drive_reward[drive] += a * (met - node.drive_reward[drive])
                kept = node.drive_reward[drive]
            self.best_reward[drive] = max(self.best_reward.get(drive, 0.0), kept)

    def planned(self, drive: str | None = None) -> dict[int, np.ndarray]:
        """Each node's planned expectation per direction (world_graph_plan.py)."""
        return plan_graph(self.nodes, self.p.path_discount, drive)

    def reward_left(self, drive: str | None = None) -> float:
        """The largest reward still remembered anywhere the arcs lead from the current node,
        as a share of the largest ever remembered (0 when none was): how much of what the rat
        has known to find is still there to plan for."""
        best = self.best_reward.get(drive, 0.0)
        if self.current is None or best <= 0:
            return 0.0
        return min(reachable_reward(self.nodes, self.current, drive) / best, 1.0)

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_arcs(self) -> int:
        return sum(len(n.arcs) for n in self.nodes.values())

    # --- learning ---------------------------------------------------------------------------
    def reinforce(self, reinforcement: float, pcl: np.ndarray,
                  more: dict[str, float] | None = None) -> float:
        """General critic/actor over place cells, then the particular node actors; ``more``:
        the reinforcement of each further drive, learnt by its own actor-critic. Returns
        hunger's TD error."""
        self._met = {None: reinforcement, **(more or {})} if self._prev_x is not None else {}
        if self._prev_x is None:
            self.last_delta = 0.0
            return 0.0
        x = pcl / max(float(pcl.sum()), 1e-12)
        # Every node's traces in one array (a copy): the node updates below are a few numpy
        # calls over all nodes, not a few per node (the same elementwise operations).
        nodes = list(self.nodes.values())
        traces = np.array([node.traces for node in nodes]).reshape(len(nodes), N_DIRECTIONS)
        delta = self._learn(reinforcement, x, self.critic, self.actor, None, nodes, traces)
        for d, r in (more or {}).items():
            self._learn(r, x, self.drive_critic[d], self.drive_actor[d], d, nodes, traces)
        traces *= self.p.trace_decay
        for node, row in zip(nodes, traces):
            node.traces[:] = row
        self.last_delta = float(delta)
        return float(delta)

    def _learn(self, reinforcement: float, x: np.ndarray, critic: np.ndarray,
               actor: np.ndarray, drive: str | None, nodes: list[Node],
               traces: np.ndarray) -> float:
        """One drive's TD step; ``traces``: the ``nodes``' traces, stacked (n, 8)."""
        p = self.p
        future = 0.0 if reinforcement < 0 else p.gamma * float(critic @ x)
        delta = reinforcement + future - float(critic @ self._prev_x)
        # Normalised steps: over place-cell input (sum 1) a plain step moves the prediction by
        # rate * |x|^2 (about 0.013 rate), which left the critic inert; this moves it by rate.
        norm = max(float(self._prev_x @ self._prev_x), 1e-12) if p.normalised else 1.0
        critic += p.critic_rate * delta * self._prev_x / norm
        if self._prev_dir is not None:
            actor[self._prev_dir] += p.actor_rate * delta * self._prev_x / norm
        if nodes:
            weights = np.array([self._weights(node, drive) for node in nodes])
            weights += p.node_rate * delta * traces
            # maximum then minimum is np.clip here (the limits are nonzero: no tie of zeros)
            np.maximum(weights, -p.weight_limit, out=weights)
            np.minimum(weights, p.weight_limit, out=weights)
            for node, row in zip(nodes, weights):
                self._weights(node, drive)[:] = row
        return float(delta)

    def mark(self, direction: int, pcl: np.ndarray) -> None:
        """The rat leaves the current node in ``direction``: eligibility and memory of the move."""
        if self.current is not None:
            self.nodes[self.current].traces[direction] = 1.0
        self._prev_x = pcl / max(float(pcl.sum()), 1e-12)
        self._prev_dir = direction
        self.steps_since_node += 1

    @staticmethod
    def _weights(node: Node, drive: str | None) -> np.ndarray:
        return node.weights if drive is None else node.drive_weights[drive]

    def _lookahead(self, node_id: int, depth: int, drive: str | None = None) -> float:
        node = self.nodes[node_id]
        best = float(self._weights(node, drive).max())
        if depth <= 0:
            return best
        for d, arc in node.arcs.items():
            best = max(best, self._arc_expectation(node, d, arc, depth - 1, drive))
        return best

    def _arc_expectation(self, node: Node, d: int, arc: Arc, depth: int,
                         drive: str | None = None) -> float:
        ahead = self._lookahead(arc.target, depth, drive) if arc.target in self.nodes else 0.0
        return (float(self._weights(node, drive)[d]) + self.p.path_discount * max(ahead, 0.0)) \
            / arc.steps

    def _drive_expectations(self, x: np.ndarray, drive: str | None) -> np.ndarray:
        actor = self.actor if drive is None else self.drive_actor[drive]
        if self.p.planning:
            # The graph is the model: its planned values replace the learnt node weights and
            # the general actor. Relative: the way that reaches reward soonest weighs
            # plan_gain, the others their share of it, so a long maze's discounts do not
            # drown the choice in the action noise; all of it scaled by how much of the best
            # reward known is still to be found, so a goal that stopped paying stops pulling.
            q = self.planned(drive)[self.current]
            if drive is None:
                for d, arc in self.nodes[self.current].arcs.items():
                    arc.expectation = float(q[d])
            best = float(q.max())
            if best <= 0:
                return q
            return self.p.plan_gain * self.reward_left(drive) * q / best
        node = self.nodes[self.current]
        ex = self._weights(node, drive).copy()
        for d, arc in node.arcs.items():
            value = self._arc_expectation(node, d, arc, self.p.path_depth - 1, drive)
            if drive is None:
                arc.expectation = value
            ex[d] = value
        return ex + actor @ x

    def expectations(self, pcl: np.ndarray,
                     drive_weights: dict[str, float] | None = None) -> np.ndarray:
        """Expected future reward of moving in each absolute direction from the current node:
        hunger's, plus each further drive's times its weight in ``drive_weights`` (hunger's
        weight there scales hunger's; absent: 1)."""
        if self.current is None:
            return np.zeros(N_DIRECTIONS)
        x = pcl / max(float(pcl.sum()), 1e-12)
        ex = self._drive_expectations(x, None)
        if not drive_weights:
            return ex
        ex = ex * drive_weights.get("hunger", 1.0)
        for d in self.more_drives:
            ex = ex + drive_weights.get(d, 0.0) * self._drive_expectations(x, d)
        return ex
