"""Host structs: the numpy dtype and the generated WGSL agree by WGSL's layout rules."""

import numpy as np
import pytest
from wgsl_layout import wgsl_struct_layout

from pywgsmoke.gpu import hoststruct
from pywgsmoke.gpu.hoststruct import Const, HostStruct


def test_vec3_after_a_scalar_is_aligned_to_sixteen():
    s = HostStruct("S", [("a", "f32"), ("b", "vec3<f32>"), ("c", "f32")])
    assert s.dtype.fields["b"][1] == 16 and s.dtype.fields["c"][1] == 28
    assert s.size == s.dtype.itemsize == 32
    size, fields = wgsl_struct_layout(s.wgsl(), "S")
    assert size == 32 and fields == {"a": (0, 4), "b": (16, 12), "c": (28, 4)}


def test_nested_arrays_and_matrices_match_the_wgsl_rules():
    inner = HostStruct("Inner", [("p", "vec3<f32>"), ("r", "f32")])
    outer = HostStruct("Outer", [("m", "mat4x4<f32>"), ("n", "u32"), ("items", "array<Inner, 3>"),
                                 ("k", "atomic<u32>"), ("v", "vec2<f32>")], nested=(inner,))
    code = inner.wgsl() + outer.wgsl()
    size, fields = wgsl_struct_layout(code, "Outer")
    assert size == outer.dtype.itemsize
    for name, (offset, _) in fields.items():
        assert outer.dtype.fields[name][1] == offset, name
    value = np.zeros((), outer.dtype)
    value["items"][2]["r"] = 5.0
    raw = np.frombuffer(value.tobytes(), np.float32)
    assert raw[(fields["items"][0] + 2 * 16 + 12) // 4] == 5.0


def test_an_array_of_vec3_is_refused():
    # Its WGSL stride (16) is not numpy's (12): the element must be padded by hand.
    with pytest.raises(ValueError, match="stride"):
        HostStruct("S", [("a", "array<vec3<f32>, 4>")])


def test_consts_print_as_wgsl():
    assert Const("A", 16).wgsl() == "const A: u32 = 16u;\n"
    assert Const("B", 0xFFFFFFFF).wgsl() == "const B: u32 = 0xffffffffu;\n"
    assert Const("C", 1e-5, "f32").wgsl() == "const C: f32 = 1e-05;\n"
    assert Const("D", 2, "f32").wgsl() == "const D: f32 = 2.0;\n"
    with pytest.raises(ValueError):
        Const("E", -1).wgsl()


def test_every_generated_include_loads():
    for name in hoststruct.GENERATED:
        text = hoststruct.generated(name)
        assert text.startswith("// Generated from Python")
