"""`node info NODE`: what ros2 prints of a node: its subscribers, publishers, service servers and clients."""

HELP = "a node's topics and services"


def add_arguments(parser) -> None:
    parser.add_argument("node_name", metavar="NODE", help="the node's full name, e.g. /hk/hk_h1")


def main(graph, args):
    graph.wait_for_graph("nodes", "topics")
    if args.node_name not in graph.nodes():
        raise SystemExit(f"Unable to find node '{args.node_name}'")
    ns, _, name = args.node_name.rpartition("/")
    ns, node = ns or "/", graph.node
    sections = (("Subscribers", node.get_subscriber_names_and_types_by_node),
                ("Publishers", node.get_publisher_names_and_types_by_node),
                ("Service Servers", node.get_service_names_and_types_by_node),
                ("Service Clients", node.get_client_names_and_types_by_node))
    print(args.node_name)
    for title, look in sections:
        print(f"  {title}:")
        for topic, types in sorted(look(name, ns)):
            print(f"    {topic}: {', '.join(types)}")
    print("  Action Servers:\n  Action Clients:")
