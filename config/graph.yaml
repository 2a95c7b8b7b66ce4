# The node graph: which nodes run, from which Python module (or executable), with which remaps and parameters.
# Swapping a controller is one line: point its module (or executable) at your own node that keeps the contract
# of docs/swapping.md. `framework: true` marks the nodes of the pre-/post-processing around H1: they run only in
# the paradigms that use it (those with framework true in hk_common.paradigms; not m).
namespace: /hk
nodes:
  - {name: hk_sim, module: hk_sim.node}
  - {name: hk_h2, module: hk_h2.node}
  - {name: hk_pre, module: hk_prepost.pre_node, framework: true}
  - {name: hk_h1, module: hk_h1.node, framework: true}
  - {name: hk_post, module: hk_prepost.post_node, framework: true}
# Other keys of a node entry:
#   executable: /path/to/program      instead of module (not with --composed)
#   remap: {from: to, ...}            passed as --ros-args -r from:=to
#   params: {key: value, ...}         passed as --ros-args -p key:=value (they beat the config file)
