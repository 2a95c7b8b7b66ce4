"""One module per verb, named noun_verb, each with HELP, ``add_arguments(parser)`` and ``main(graph, args)`` (an
exit status, or None for 0), as ros2cli's VerbExtension has them."""

VERBS = {"node": ("list", "info"), "topic": ("list", "info", "echo", "hz"), "param": ("list", "get", "set")}
