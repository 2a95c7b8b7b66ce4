"""`topic list [-t]`: every topic of the graph, with its type on request."""

HELP = "the graph's topics"


def add_arguments(parser) -> None:
    parser.add_argument("-t", "--show-types", action="store_true", help="show each topic's type")


def main(graph, args):
    graph.wait_for_graph("topics")
    for name, types in sorted(graph.node.get_topic_names_and_types()):
        print(f"{name} [{', '.join(types)}]" if args.show_types else name)
