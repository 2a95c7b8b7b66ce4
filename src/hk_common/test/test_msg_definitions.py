"""ros2msg definitions from the installed interface files, with their dependencies, as rosbag2 writes them."""
import pytest

from hk_common.msg_definitions import SEPARATOR, definition


def fields(text: str) -> list[str]:
    """The lines that are not comments or blank, comments cut off."""
    return [line.split("#", 1)[0].strip() for line in text.splitlines() if line.split("#", 1)[0].strip()]


def test_a_type_with_nested_types_lists_each_dependency_once_in_order():
    text = definition("std_msgs/msg/Float64MultiArray")
    assert fields(text) == ["MultiArrayLayout  layout", "float64[]         data", SEPARATOR,
                            "MSG: std_msgs/MultiArrayLayout", "MultiArrayDimension[] dim", "uint32 data_offset",
                            SEPARATOR, "MSG: std_msgs/MultiArrayDimension", "string label", "uint32 size",
                            "uint32 stride"]
    diagnostics = definition("diagnostic_msgs/msg/DiagnosticArray")
    assert [line for line in fields(diagnostics) if line.startswith("MSG:")] == [
        "MSG: std_msgs/Header", "MSG: builtin_interfaces/Time", "MSG: diagnostic_msgs/DiagnosticStatus",
        "MSG: diagnostic_msgs/KeyValue"]
    assert "byte OK=0" in fields(diagnostics)              # constants are kept, and are no dependency


def test_a_type_without_an_interface_file_is_an_error():
    with pytest.raises(LookupError, match="nosuch_msgs/msg/Thing"):
        definition("nosuch_msgs/msg/Thing")
