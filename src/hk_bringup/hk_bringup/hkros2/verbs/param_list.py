"""`param list NODE`: the names of a node's parameters."""

HELP = "a node's parameters"


def add_arguments(parser) -> None:
    parser.add_argument("node_name", metavar="NODE")


def main(graph, args):
    from rcl_interfaces.srv import ListParameters
    graph.known_node(args.node_name)
    result = graph.call(ListParameters, f"{args.node_name}/list_parameters", ListParameters.Request())
    print(f"{args.node_name}:")
    for name in sorted(result.result.names):
        print(f"  {name}")
