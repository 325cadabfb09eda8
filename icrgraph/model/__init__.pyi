from ._joints import JointKind as JointKind
from ._joints import Profile as Profile
from ._kinds import KINDS as KINDS
from ._kinds import Cam as Cam
from ._kinds import Gear as Gear
from ._kinds import PinInSlot as PinInSlot
from ._kinds import Point as Point
from ._kinds import Prismatic as Prismatic
from ._kinds import Revolute as Revolute
from ._kinds import Rolling as Rolling
from ._kinds import kind as kind
from ._library import DEFAULT_MECHANISM as DEFAULT_MECHANISM
from ._library import bundled_names as bundled_names
from ._library import bundled_path as bundled_path
from ._library import load as load
from ._mechanism import Mechanism as Mechanism
from ._mechanism import read_mechanism as read_mechanism
from ._mechanism import write_mechanism as write_mechanism
from ._parts import Joint as Joint
from ._parts import Link as Link
from ._reader import MAX_COORDINATE as MAX_COORDINATE
from ._reader import MAX_JOINTS as MAX_JOINTS
from ._reader import MAX_LINKS as MAX_LINKS
from ._reader import MIN_SPAN as MIN_SPAN
from ._reader import read_fields as read_fields
from ._reader import schema as schema
from ._writer import (
    dump_mechanism as dump_mechanism,
)
from ._yaml import MAX_BYTES as MAX_BYTES
from ._yaml import MAX_DEPTH as MAX_DEPTH
from ._yaml import MAX_NODES as MAX_NODES
from ._yaml import Document as Document
from ._yaml import compose_document as compose_document
from ._yaml import read_text as read_text

__all__ = [
    "DEFAULT_MECHANISM",
    "KINDS",
    "MAX_BYTES",
    "MAX_COORDINATE",
    "MAX_DEPTH",
    "MAX_JOINTS",
    "MAX_LINKS",
    "MAX_NODES",
    "MIN_SPAN",
    "Cam",
    "Document",
    "Gear",
    "Joint",
    "JointKind",
    "Link",
    "Mechanism",
    "PinInSlot",
    "Point",
    "Prismatic",
    "Profile",
    "Revolute",
    "Rolling",
    "bundled_names",
    "bundled_path",
    "compose_document",
    "dump_mechanism",
    "kind",
    "load",
    "read_fields",
    "read_mechanism",
    "read_text",
    "schema",
    "write_mechanism",
]
