"""An interactive viewer: one self-contained HTML file (no network, no server).

The frames are computed here, by icrgraph: for a kinematically redundant robot, configurations
along its self-motion (the platform held), with the distinct platform centres ICR(ground,
platform) of its sub-mechanisms, the paper's d and a measure; for a linkage of mobility 1,
configurations as its input is driven, with every centre and the output's value. The page
draws them in SVG with a small script: a slider picks the frame, and a curve of the measure
(or the output) carries the current point.
"""

from __future__ import annotations

import html
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from icrgraph._types import Array
from icrgraph.errors import IcrGraphError, MobilityError
from icrgraph.geometry import cartesian, convex_hull
from icrgraph.icr._plan import check_bodies
from icrgraph.measures import DEFAULT_MEASURE
from icrgraph.model._kinds import KINDS
from icrgraph.model._mechanism import Mechanism
from icrgraph.structure._chain import free_chain

__all__ = ["View", "view", "view_data"]



def _xy(h: Array) -> list[float] | None:
    """Return a canonical homogeneous point as [x, y], None at infinity or undefined."""
    xy = cartesian(h)
    return [float(xy[0]), float(xy[1])] if np.isfinite(xy).all() else None


def _number(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _shapes(m: Mechanism) -> list[dict[str, Any]]:
    """Return what is drawn of each moving link: the joints its outline joins, in hull order."""
    shapes = []
    for k, link in enumerate(m.links):
        if link.name == m.ground:
            continue
        joined = [m.joint_index(j.name) for j in m.joints_of(link.name)
                  if KINDS[j.type].outlines(j.links, link.name)]
        if len(joined) >= 3:   # a plate: its hull, in the file's configuration's order
            hull = convex_hull(m.points[joined])
            order = [joined[int(np.argmin(np.hypot(*(m.points[joined] - p).T)))] for p in hull]
            joined = order
        shapes.append({"link": link.name, "joints": joined, "colour": k})
    return shapes


#: The most frames a view holds (each is a solve, and the page carries them all).
MAX_FRAMES = 5000


def view_data(mechanism: Mechanism, *, frames: int = 121, measure: str = DEFAULT_MEASURE
              ) -> dict[str, Any]:
    """Compute the viewer's frames and what it draws, as plain data.

    No NaN: null where undefined.

    Parameters
    ----------
    mechanism : Mechanism
        A kinematically redundant robot (its self-motion), or a linkage of mobility 1 (driven
        by its input).
    frames : int
        At most this many frames.
    measure : str
        The robot's measure carried by the curve (a name in the registry).

    Returns
    -------
    dict
        ``kind`` ("self-motion" or "drive"), ``parameter``, ``frames`` (each with ``value``,
        ``joints``, ``centres`` and, for a robot, ``d`` and ``measure``), ``start``,
        ``shapes``, ``labels`` and the curve's ``axis`` names.

    Raises
    ------
    IcrGraphError
        If the mechanism neither has kinematic redundancy nor mobility 1.

    Examples
    --------
    >>> import icrgraph
    >>> data = view_data(icrgraph.load("baron2018-rpr"), frames=11)
    >>> data["kind"], data["parameter"], len(data["frames"][0]["centres"])
    ('self-motion', 'P3', 3)
    """
    from icrgraph.structure._topology import topology

    if not 2 <= frames <= MAX_FRAMES:
        raise IcrGraphError(f"a view has from 2 to {MAX_FRAMES:,} frames; got {frames}")
    m = mechanism
    check_bodies(len(free_chain(m).bodies) - (1 if m.platform is not None else 0), m.name)
    info = topology(m)
    if m.platform is not None and info.kinematic_redundancy >= 1:
        return _robot_frames(m, frames, measure)
    if info.mobility_free == 1:
        return _linkage_frames(m, frames)
    free = [a.name for a in m.actuators]
    raise MobilityError(
        f"{m.name} has mobility {info.mobility_free} and kinematic redundancy "
        f"{info.kinematic_redundancy}: the viewer moves a robot's self-motion or drives a "
        "linkage of mobility 1",
        [("--lock", f"hold some of its actuators (--lock NAMES: of {', '.join(free)})")]
        if info.mobility_free > 1 and free else [])


def _robot_frames(m: Mechanism, frames: int, measure: str) -> dict[str, Any]:
    from icrgraph.analysis._analysis import analyze
    from icrgraph.measures import measure as lookup
    from icrgraph.robot._robot import Robot

    lookup(measure)
    robot = Robot.of(m)
    sweep = robot.self_motion()
    keep = np.flatnonzero(sweep.in_range & np.isfinite(sweep.states.z).all(axis=1))
    if len(keep) > frames:
        keep = keep[np.unique(np.round(np.linspace(0, len(keep) - 1, frames)).astype(int))]
    states = sweep.states[keep]
    found = robot.evaluate_states(states, measures=[measure])
    centres = found.centres
    first = analyze(robot)
    fixed, moving = first.fixed_group, first.moving_group
    parameter = sweep.parameter
    scale = math.degrees(1.0) if parameter.angular else 1.0
    out = []
    for k in range(len(keep)):
        # (no d where no centre moves with the redundancy, or there is one centre)
        a, b = ((None, None) if fixed is None or moving is None else
                (_xy(centres[k, fixed]), _xy(centres[k, moving])))
        out.append({"value": float(sweep.values[keep[k]] * scale),
                    "joints": found.points[k].tolist(),
                    "centres": [_xy(h) for h in centres[k]],
                    "d": [a, b] if a is not None and b is not None else None,
                    "measure": _number(float(found.values[measure][k]))})
    start = int(np.argmin(np.abs(keep - sweep.start)))
    return {"mechanism": m.name, "title": m.title, "units": m.units, "kind": "self-motion",
            "parameter": parameter.name, "unit": "deg" if parameter.angular else m.units,
            "curve": measure, "frames": out, "start": start, "shapes": _shapes(m),
            "labels": [robot.singularity.group_label(g) for g in range(robot.groups)],
            "joint_names": list(m.joint_names), "size": m.size}


def _linkage_frames(m: Mechanism, frames: int) -> dict[str, Any]:
    from icrgraph.analysis._centrodes import drive_linkage
    from icrgraph.icr._plan import icr_plan

    plan = icr_plan(m, actuators="free")
    model, parameter, reached, states = drive_linkage(m, count=frames)
    points, axes = model.points(states), model.axes(states)
    found = plan.evaluate(points, axes).homogeneous
    others = [p for p in model.parameters if p.name != parameter.name and p.at_joint
              and m.ground in m.joint(p.name).links]
    output = others[-1] if others else None
    outputs = model.values(states, [output]) if output is not None else None
    scale = math.degrees(1.0) if parameter.angular else 1.0
    out_scale = math.degrees(1.0) if output is not None and output.angular else 1.0
    bodies = plan.chain.bodies
    out = []
    for k in range(len(reached)):
        out.append({"value": float(reached[k] * scale), "joints": points[k].tolist(),
                    "centres": [_xy(h) for h in found[k]],
                    "measure": None if outputs is None else _number(outputs[k, 0] * out_scale)})
    return {"mechanism": m.name, "title": m.title, "units": m.units, "kind": "drive",
            "parameter": parameter.name, "unit": "deg" if parameter.angular else m.units,
            "curve": "" if output is None else f"{output.name}"
            + (" (deg)" if output.angular else ""),
            "frames": out, "start": 0, "shapes": _shapes(m),
            "labels": [f"{bodies[i]},{bodies[j]}" for i, j in plan.chain.body_pairs],
            "joint_names": list(m.joint_names), "size": m.size}


@dataclass(frozen=True)
class View:
    """An interactive view: its data and the self-contained page.

    It shows itself in a notebook (in a frame of its own, so that its script runs there).

    Examples
    --------
    >>> import icrgraph
    >>> page = view(icrgraph.load("fourbar"), frames=3)
    >>> page.data["kind"], page.html.startswith("<!DOCTYPE html>")
    ('drive', True)
    """

    data: dict[str, Any]

    @property
    def html(self) -> str:
        """The page: the data, a stylesheet and a small script, nothing fetched."""
        payload = json.dumps(self.data, allow_nan=False, separators=(",", ":"))
        # inside a <script> element, "</" would end it and "<!--" change how it ends: no "<",
        # ">" or "&" is left in the text (JSON reads \u003c as "<")
        payload = (payload.replace("<", "\\u003c").replace(">", "\\u003e")
                   .replace("&", "\\u0026"))
        title = html.escape(f"icrgraph view: {self.data['mechanism']}")
        # one pass: a name that holds a placeholder is not filled in again
        fill = {"@TITLE@": title, "@DATA@": payload}
        return re.sub("@TITLE@|@DATA@", lambda m: fill[m.group(0)], _PAGE)

    def write(self, path: str | Path, *, overwrite: bool = False) -> Path:
        """Write the page to ``path``, atomically.

        An existing file is kept unless ``overwrite``.

        Parameters
        ----------
        path : str or Path
            An .html file.
        overwrite : bool
            Whether to replace an existing file.

        Returns
        -------
        Path
            The file written.

        Raises
        ------
        OutputPathError
            If the file cannot be written there.

        Examples
        --------
        >>> import icrgraph
        >>> import pathlib, tempfile
        >>> target = pathlib.Path(tempfile.mkdtemp()) / "v.html"
        >>> view(icrgraph.load("fourbar"), frames=3).write(target).name
        'v.html'
        """
        from icrgraph._files import check_outputs, write_atomic

        check_outputs([path], overwrite=overwrite, suffixes=[(".html", ".htm")])
        write_atomic(path, self.html)
        return Path(path)

    def _repr_html_(self) -> str:
        return (f'<iframe srcdoc="{html.escape(self.html, quote=True)}" width="100%" '
                'height="620" style="border:none"></iframe>')


def view(mechanism: Mechanism, *, frames: int = 121, measure: str = DEFAULT_MEASURE) -> View:
    """Build the interactive view of ``mechanism`` (see :func:`view_data`).

    Parameters
    ----------
    mechanism : Mechanism
        A kinematically redundant robot or a linkage of mobility 1.
    frames : int
        At most this many frames.
    measure : str
        The robot's measure on the curve.

    Returns
    -------
    View
        Its ``html`` page, ``write(path)``, and a notebook display.

    Examples
    --------
    >>> import icrgraph
    >>> page = view(icrgraph.load("fourbar"), frames=5).html
    >>> "<svg" in page and "src=" not in page and "href=" not in page   # nothing fetched
    True
    """
    return View(view_data(mechanism, frames=frames, measure=measure))


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>@TITLE@</title>
<style>
body{font:14px system-ui,sans-serif;margin:12px;color:#222}
#stage{border:1px solid #ccc;background:#fff}
.link{fill:none;stroke-linecap:round;stroke-linejoin:round}
.plate{fill-opacity:.18}
.joint{fill:#fff;stroke:#000}
.centre{fill:#c0392b}
.d{stroke:#1f4e9c}
.label{fill:#333}
.axis{font-size:11px;fill:#333}
#curve{border:1px solid #ccc;background:#fff}
#controls{margin:8px 0}
#frame{width:420px;vertical-align:middle}
</style></head><body>
<div id="heading"></div>
<div id="controls"><input type="range" id="frame" min="0" step="1">
<span id="readout"></span></div>
<svg id="stage" width="620" height="460"></svg>
<svg id="curve" width="620" height="160"></svg>
<script id="data" type="application/json">@DATA@</script>
<script>
(function(){
"use strict";
var data=JSON.parse(document.getElementById("data").textContent);
var NS="http://www.w3.org/2000/svg";
var colours=["#1f77b4","#ff7f0e","#2ca02c","#d62728","#9467bd","#8c564b","#e377c2",
 "#7f7f7f","#bcbd22","#17becf"];
function el(name,attrs,parent){var e=document.createElementNS(NS,name);
 for(var k in attrs){e.setAttribute(k,attrs[k]);} if(parent){parent.appendChild(e);} return e;}
var frames=data.frames, stage=document.getElementById("stage");
// the view: every joint of every frame, with a margin; y up (the world's), by a transform
var xs=[],ys=[];
frames.forEach(function(f){f.joints.forEach(function(p){xs.push(p[0]);ys.push(p[1]);});});
var pad=0.15*data.size, x0=Math.min.apply(null,xs)-pad, x1=Math.max.apply(null,xs)+pad;
var y0=Math.min.apply(null,ys)-pad, y1=Math.max.apply(null,ys)+pad;
stage.setAttribute("viewBox",x0+" "+(-y1)+" "+(x1-x0)+" "+(y1-y0));
var world=el("g",{transform:"scale(1,-1)"},stage);
var unit=(x1-x0)/620;
var shapes=data.shapes.map(function(s){
 var plate=s.joints.length>=3;
 return el(plate?"polygon":"polyline",{"class":plate?"link plate":"link",
  stroke:colours[s.colour%10],fill:plate?colours[s.colour%10]:"none",
  "stroke-width":3*unit,"data-link":s.link},world);});
var joints=data.joint_names.map(function(n){return el("circle",{"class":"joint",r:4*unit,
 "stroke-width":1.3*unit,"data-joint":n},world);});
var dline=el("line",{"class":"d","stroke-width":2*unit},world);
var centres=data.labels.map(function(n){return el("circle",{"class":"centre",r:5*unit,
 "data-label":n},world);});
var texts=data.labels.map(function(n){var t=el("text",{"class":"label",
 "font-size":11*unit},stage); t.textContent=n; return t;});
// the curve
var curve=document.getElementById("curve"), W=620, H=160, m=34;
var vs=frames.map(function(f){return f.value;}), ms=frames.map(function(f){return f.measure;});
var good=ms.filter(function(v){return v!==null;});
var v0=Math.min.apply(null,vs), v1=Math.max.apply(null,vs);
var m0=good.length?Math.min.apply(null,good):0, m1=good.length?Math.max.apply(null,good):1;
if(m1===m0){m1=m0+1;} if(v1===v0){v1=v0+1;}
function cx(v){return m+(W-2*m)*(v-v0)/(v1-v0);}
function cy(v){return H-m+(-(H-2*m))*(v-m0)/(m1-m0);}
var path="";
frames.forEach(function(f){ if(f.measure===null){return;}
 path+=(path?"L":"M")+cx(f.value).toFixed(2)+","+cy(f.measure).toFixed(2);});
el("path",{d:path,fill:"none",stroke:"#444","stroke-width":1.5},curve);
el("line",{x1:m,y1:H-m,x2:W-m,y2:H-m,stroke:"#999"},curve);
var xl=el("text",{x:W/2,y:H-8,"text-anchor":"middle","class":"axis"},curve);
xl.textContent=data.parameter+(data.unit?" ("+data.unit+")":"");
var yl=el("text",{x:4,y:14,"class":"axis"},curve); yl.textContent=data.curve;
var marker=el("circle",{id:"marker",r:5,fill:"#c0392b"},curve);
document.getElementById("heading").textContent=data.mechanism+
 (data.title?": "+data.title:"")+(data.kind==="self-motion"?
 " - its self-motion, the platform held":" - driven by "+data.parameter);
var slider=document.getElementById("frame");
slider.max=frames.length-1; slider.value=data.start;
function show(k){
 var f=frames[k];
 data.shapes.forEach(function(s,i){shapes[i].setAttribute("points",
  s.joints.map(function(j){return f.joints[j][0]+","+f.joints[j][1];}).join(" "));});
 f.joints.forEach(function(p,i){joints[i].setAttribute("cx",p[0]);joints[i].setAttribute("cy",p[1]);});
 f.centres.forEach(function(c,i){
  var shown=c!==null; centres[i].style.display=shown?"":"none";
  texts[i].style.display=shown?"":"none";
  if(shown){centres[i].setAttribute("cx",c[0]);centres[i].setAttribute("cy",c[1]);
   texts[i].setAttribute("x",c[0]+5*unit);texts[i].setAttribute("y",-c[1]-5*unit);}});
 if(f.d){dline.style.display="";dline.setAttribute("x1",f.d[0][0]);dline.setAttribute("y1",f.d[0][1]);
  dline.setAttribute("x2",f.d[1][0]);dline.setAttribute("y2",f.d[1][1]);}
 else{dline.style.display="none";}
 if(f.measure!==null){marker.style.display="";marker.setAttribute("cx",cx(f.value));
  marker.setAttribute("cy",cy(f.measure));} else {marker.style.display="none";}
 document.getElementById("readout").textContent=data.parameter+" = "+f.value.toFixed(3)+
  (data.unit?" "+data.unit:"")+"   "+data.curve+" = "+
  (f.measure===null?"undefined":f.measure.toPrecision(6));
 document.body.setAttribute("data-frame",k);
}
slider.addEventListener("input",function(){show(+slider.value);});
show(data.start);
})();
</script></body></html>
"""
