"""`node list`: every node of the graph, by its full name."""

HELP = "the graph's nodes"


def add_arguments(parser) -> None:
    pass


def main(graph, args):
    graph.wait_for_graph()
    for name in sorted(graph.nodes()):
        print(name)
