"""hkros2: a small stand-in for the stock `ros2` CLI (not installable from PyPI), on rclpy, with the same verbs and
output shape; scripts/hkros2.py runs it. Its shape is ros2cli's: one module per verb (``verbs/``, each with
``add_arguments(parser)`` and ``main(graph, args)``), the graph they read in ``graph.py``.

It finds a running graph by its run directory (--run RUN_DIR: its graph.json names the domain and the nodes), by
its domain id (--domain-id, $ROS_DOMAIN_ID), or else the one graph that run_graph.py runs on this machine (with
several, it lists them to pick from).

    hkros2.py [--domain-id N | --run RUN_DIR] node list
    hkros2.py ... node info NODE
    hkros2.py ... topic list [-t]
    hkros2.py ... topic info TOPIC
    hkros2.py ... topic echo TOPIC [--once] [--flow-style]
    hkros2.py ... topic hz TOPIC [--window MESSAGES]
    hkros2.py ... param list NODE
    hkros2.py ... param get NODE NAME
    hkros2.py ... param set NODE NAME VALUE

Its manners are ros2's: `topic echo` prints each message as block-style YAML and `topic hz` the rate every second,
both until Ctrl-C, and both wait for a topic that is not there yet; Ctrl-C ends any verb quietly with exit status
2, SIGTERM with 15 (what ros2 returns); a node or topic that the graph does not have is an error as soon as the
graph is known. With a full ROS 2 Jazzy install the stock commands do the same against the same graph: `ros2 node
list`, `ros2 topic list -t`, `ros2 topic echo /hk/b`, `ros2 param set /hk/hk_h1 eps 0.05`, ... (with
ROS_DOMAIN_ID set; the README says which verbs work and how well).
"""
