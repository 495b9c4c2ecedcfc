"""The UAV2 design grammar and its three representations: tree, sequence and low-level netlist.

Read in this order: ``nodes`` (the typed grammar), ``tree_io`` (``design_tree.json``),
``sequence`` (``design_seq.json``), ``validate``, ``symmetry`` and ``compile`` (the netlist
compiler, producing ``design_low_level.json`` via ``netlist``), then ``generator`` (the
probabilistic generator, with ``gen_random``) and ``sizing`` (battery-driven fuselage sizing).
"""

from .compile import compile_netlist
from .generator import DEFAULT_CONFIG, Generator, GeneratorConfig
from .netlist import Component, Connection, Netlist, Parameter, load_netlist, save_netlist
from .nodes import GENERATOR_VERSION, DesignTree
from .sequence import dumps_sequence, from_sequence, load_sequence, loads_sequence, save_sequence, to_sequence
from .tree_io import dumps_tree, load_tree, loads_tree, save_tree, tree_from_dict, tree_to_dict
from .validate import Limits, PartCounts, Problem, check, count_parts, validate

__all__ = [
    "GENERATOR_VERSION", "DesignTree", "Component", "Connection", "Netlist", "Parameter",
    "compile_netlist", "load_netlist", "save_netlist",
    "to_sequence", "from_sequence", "dumps_sequence", "loads_sequence", "load_sequence", "save_sequence",
    "tree_from_dict", "tree_to_dict", "dumps_tree", "loads_tree", "load_tree", "save_tree",
    "Limits", "PartCounts", "Problem", "validate", "check", "count_parts",
    "DEFAULT_CONFIG", "Generator", "GeneratorConfig",
]
