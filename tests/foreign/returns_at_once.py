"""A module whose main() creates nothing and returns: the supervisor must say so, not just 'exit code 0'."""


def main():
    return 0
