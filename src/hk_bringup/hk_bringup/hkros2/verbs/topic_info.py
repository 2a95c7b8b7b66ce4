"""`topic info TOPIC`: its type and how many publishers and subscriptions it has."""

HELP = "a topic's type and endpoint counts"


def add_arguments(parser) -> None:
    parser.add_argument("topic_name", metavar="TOPIC")


def main(graph, args):
    # The counts need every endpoint: wait for the nodes too (their names arrive after their endpoints).
    graph.wait_for_graph("nodes", "topics")
    topic = args.topic_name
    types = dict(graph.node.get_topic_names_and_types()).get(topic)
    if not types:
        raise SystemExit(f"Unknown topic '{topic}'")
    print(f"Type: {types[0]}")
    print(f"Publisher count: {graph.node.count_publishers(topic)}")
    print(f"Subscription count: {graph.node.count_subscribers(topic)}")
