"""``RerunRecording``: an ``Observer`` that writes what the robot sees, knows and plans to a ``.rrd``.

Timelines: ``frame`` (the recording's frame count), ``robot_time`` (seconds at 10 Hz) and ``run``
(which run or trial). Per frame:

- ``camera/image`` (JPEG), ``camera/blob`` (the blob's box), ``camera/centroid``, ``robot/beam``;
- ``en/experience``, ``en/action/v``, ``en/action/w``, ``en/time_to_goal_s`` and ``en/p_goal`` as
  scalars, ``en/mode`` as a text log when it changes (explore / follow / wander / avoid);
- ``en/network``: the experiences as graph nodes at their (x, y), coloured by P(goal) (grey without
  a plan), the links as edges, logged again whenever the links change; ``en/best``: each
  experience's best link; ``en/current``: the current experience;
- in simulation ``world/robot``, ``world/path``, ``world/object``, ``world/scan`` and, in the
  arena, ``world/walls``: the floor from above, metres.

The file is written under a temporary name and renamed into place by ``close``: a killed run leaves
no ``.rrd`` that claims to be whole. Each run's story (frames exploring and following, the
experiences it spent most time in, its frames in the recording) is kept in ``stories``.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections import Counter
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import rerun as rr

from expnet.robot.agent import Agent, Perceived
from expnet.robot.control import Command
from expnet.viz.scene import ARENA_HALF_M, current_plan, graph, graph_position, p_colour, top_down

FLUSH_FRAMES = 500  # frames buffered before they are sent as columns
BUFFERS = ("frame", "run", "jpeg", "box", "centroid", "blob_n", "beam", "experience", "action", "p_goal",
           "time_to_goal", "current", "robot", "object", "hits")  # fmt: skip


def _empty() -> dict[str, list[Any]]:
    return {key: [] for key in BUFFERS}


class RerunRecording:
    """Writes one ``.rrd`` at ``path`` (one recording, ``recording_id``) until ``close``."""

    def __init__(self, path: str | Path, recording_id: str, *, jpeg_quality: int = 80) -> None:
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.name}.part")
        self.rec = rr.RecordingStream("expnet", recording_id=recording_id)
        self.rec.save(str(self.tmp))
        self.quality = jpeg_quality
        self.frames = 0
        self.runs = -1
        self.stories: list[dict[str, Any]] = []
        self._agent: Agent | None = None
        self._world: Any = None
        self._links = -1
        self._mode = ""
        self._path: list[tuple[float, float]] = []
        self._buffer = _empty()

    def start(self, name: str, agent: Agent, world: Any | None) -> None:
        self.runs += 1
        self._agent, self._world, self._links, self._mode, self._path = agent, world, -1, "", []
        self._story: dict[str, Any] = {
            "name": name,
            "first_frame": self.frames,
            "frames": 0,
            "explore": 0,
            "follow": 0,
        }
        self._visits: Counter[int] = Counter()
        self._at(self.frames)
        self.rec.log("run", rr.TextLog(name))
        if world is not None and getattr(world, "scene", "") == "arena":
            h = ARENA_HALF_M
            self.rec.log(
                "world/walls", rr.LineStrips2D([[[-h, -h], [h, -h], [h, h], [-h, h], [-h, -h]]]), static=True
            )

    def frame(self, seen: Perceived, command: Command) -> None:
        agent = self._agent
        assert agent is not None, "start() first"
        route = current_plan(agent)
        if command.mode != self._mode or agent.network.link_version != self._links:
            self._flush()  # the frames before this one; what follows is logged at this frame's time
            self._at(self.frames)
            if command.mode != self._mode:
                self.rec.log("en/mode", rr.TextLog(command.mode))
                self._mode = command.mode
            if agent.network.link_version != self._links:
                self._links = agent.network.link_version
                self._log_network(route)
        b = self._buffer
        frame, s = seen.frame, seen.sensation
        b["frame"].append(self.frames)
        b["run"].append(self.runs)
        jpeg = b""
        if frame.image is not None:
            ok, data = cv2.imencode(".jpg", frame.image[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, self.quality])
            jpeg = data.tobytes() if ok else b""
        b["jpeg"].append(jpeg)
        blob = agent.blob
        seen_blob = blob is not None and blob.detected
        if seen_blob:
            assert blob is not None
            left, top, width, height = blob.bbox
            b["box"].append((left + width / 2, top + height / 2, width / 2, height / 2))
            b["centroid"].append((blob.x, blob.y))
        b["blob_n"].append(int(seen_blob))
        b["beam"].append(float(bool(s["haptic"])))
        b["experience"].append(float(seen.experience))
        b["action"].append((float(command.motor[0]), float(command.motor[1])))
        p = t = math.nan
        if route is not None:
            p = route.p_goal(seen.experience)
            t = route.time_to_goal(seen.experience) / agent.params.frame_rate_hz
        b["p_goal"].append(p)
        b["time_to_goal"].append(t if math.isfinite(t) else math.nan)
        b["current"].append(graph_position(agent.network, seen.experience))
        if self._world is not None:
            self._world_frame(frame.scan)
        self._count(seen, command)
        if len(b["frame"]) >= FLUSH_FRAMES:
            self._flush()

    def _at(self, frame: int) -> None:
        assert self._agent is not None
        self.rec.set_time("frame", sequence=frame)
        self.rec.set_time("robot_time", duration=frame / self._agent.params.frame_rate_hz)
        self.rec.set_time("run", sequence=self.runs)

    def _flush(self) -> None:
        """Send the buffered frames as columns (one call per entity, not one per frame)."""
        b, rec = self._buffer, self.rec
        n = len(b["frame"])
        if n == 0 or self._agent is None:
            return
        frames = np.asarray(b["frame"])
        index = [
            rr.TimeColumn("frame", sequence=frames),
            rr.TimeColumn("robot_time", duration=frames / self._agent.params.frame_rate_hz),
            rr.TimeColumn("run", sequence=np.asarray(b["run"])),
        ]
        shown = [k for k, j in enumerate(b["jpeg"]) if j]
        if shown:
            image_index = [
                rr.TimeColumn("frame", sequence=frames[shown]),
                rr.TimeColumn("robot_time", duration=frames[shown] / self._agent.params.frame_rate_hz),
                rr.TimeColumn("run", sequence=np.asarray(b["run"])[shown]),
            ]
            images = rr.EncodedImage.columns(
                blob=[b["jpeg"][k] for k in shown], media_type=["image/jpeg"] * len(shown)
            )
            rec.send_columns("camera/image", indexes=image_index, columns=images)
        counts = b["blob_n"]
        boxes = np.asarray(b["box"], dtype=float).reshape(-1, 4)
        rec.send_columns("camera/blob", indexes=index,
                         columns=rr.Boxes2D.columns(centers=boxes[:, :2], half_sizes=boxes[:, 2:]).partition(counts))  # fmt: skip
        centroids = np.asarray(b["centroid"], dtype=float).reshape(-1, 2)
        rec.send_columns(
            "camera/centroid",
            indexes=index,
            columns=rr.Points2D.columns(positions=centroids).partition(counts),
        )
        for entity, key in (("robot/beam", "beam"), ("en/experience", "experience"), ("en/p_goal", "p_goal"),
                            ("en/time_to_goal_s", "time_to_goal")):  # fmt: skip
            rec.send_columns(
                entity, indexes=index, columns=rr.Scalars.columns(scalars=np.asarray(b[key], dtype=float))
            )
        action = rr.Scalars.columns(scalars=np.asarray(b["action"], dtype=float).reshape(-1)).partition(
            [2] * n
        )
        rec.send_columns("en/action", indexes=index, columns=action)  # v mm/s and w deg/s, two series
        ones = [1] * n
        current = rr.Points2D.columns(positions=np.asarray(b["current"], dtype=float)).partition(ones)
        rec.send_columns("en/current", indexes=index, columns=current)
        if b["robot"]:
            robot = np.asarray(b["robot"], dtype=float)
            rec.send_columns("world/robot", indexes=index,
                             columns=rr.Arrows2D.columns(origins=robot[:, :2], vectors=robot[:, 2:]).partition(ones))  # fmt: skip
            objects = rr.Points2D.columns(positions=np.asarray(b["object"], dtype=float)).partition(ones)
            rec.send_columns("world/object", indexes=index, columns=objects)
            hits = np.concatenate(b["hits"]) if b["hits"] else np.zeros((0, 2))
            rec.send_columns("world/scan", indexes=index,
                             columns=rr.Points2D.columns(positions=hits).partition([len(h) for h in b["hits"]]))  # fmt: skip
            self._at(int(frames[-1]))
            rec.log("world/path", rr.LineStrips2D([self._path]))
        self._buffer = _empty()

    def _log_network(self, route: Any) -> None:
        assert self._agent is not None
        g = graph(self._agent.network, route)
        ids = [str(i) for i in range(len(g.positions))]
        colours = [p_colour(p) for p in g.p_goal]
        labels = [i if not np.isfinite(p) else f"{i} P={p:.2f}" for i, p in zip(ids, g.p_goal, strict=True)]
        nodes = rr.GraphNodes(node_ids=ids, positions=g.positions, colors=colours, labels=labels)
        edges = [(str(a), str(b)) for a, b in g.edges]
        self.rec.log("en/network", nodes, rr.GraphEdges(edges=edges, graph_type="directed"))
        best = rr.GraphNodes(node_ids=ids, positions=g.positions, colors=colours)
        self.rec.log(
            "en/best", best, rr.GraphEdges(edges=[(str(a), str(b)) for a, b in g.best], graph_type="directed")
        )

    def _world_frame(self, scan: Any) -> None:
        assert self._agent is not None
        laser = getattr(self._agent.robot, "laser", None)
        view = top_down(self._world, scan, getattr(laser, "angles", None), getattr(laser, "max_range", 4.0))
        x, y, yaw = view.robot
        self._path.append((x, y))
        self._buffer["robot"].append((x, y, 0.3 * math.cos(yaw), 0.3 * math.sin(yaw)))
        self._buffer["object"].append(view.marker)
        self._buffer["hits"].append(view.hits)

    def _count(self, seen: Perceived, command: Command) -> None:
        self.frames += 1
        story = self._story
        story["frames"] += 1
        story["explore"] += command.mode == "explore"
        story["follow"] += command.mode == "follow"
        self._visits[seen.experience] += 1

    def end(self) -> None:
        if self._agent is None:
            return
        self._flush()
        story = self._story
        story["last_frame"] = self.frames - 1
        network = self._agent.network
        top = self._visits.most_common(3)
        story["experiences"] = [
            {"id": e, "frames": n, **{k: network.features(e)[k] for k in ("detected", "x", "y")}}
            for e, n in top
        ]
        self.stories.append(story)
        self._agent = None

    def close(self) -> None:
        """Finish the file and put it in place (atomic); a recording of no frames (a resumed study
        that had already finished) leaves no file."""
        if self.frames == 0:
            self.abandon()
            return
        self.rec.flush()
        self.rec.disconnect()
        os.replace(self.tmp, self.path)

    def abandon(self) -> None:
        """Drop the unfinished file (the run failed or was stopped)."""
        with contextlib.suppress(Exception):
            self.rec.disconnect()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.tmp)
