"""SSP files as other tools write them (issue #9, items 4, 5 and the .ssv
part of 9): geometry and annotations on connections are accepted, no
parameter binding is dropped silently, mappings and units are reported,
Enumeration values are read like Integers, numbers follow xs:double/xs:int.

The system: int (Integrator, x0 = 1) and g (Gain, k = -0.5) in a loop, so
with h = 0.1 explicit Euler gives x_k = (1 + k h)^k0 x0 = 0.95^k."""
import math
import warnings
import zipfile

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, System, read_ssp,
                               simulate_system, write_ssp)

H = 0.1
STEPS = np.arange(11)
LINK = '<ssd:Connection startElement="int" startConnector="x" endElement="g" endConnector="u" />'
G_BINDING = '<ssd:ParameterBinding source="resources/base/g.ssv" />'
G_VALUE = '<ssv:Real value="-0.5" />'


@pytest.fixture
def folder(tmp_path):
    """The loop as an unpacked SSP folder (parameter set 'base')."""
    fmus = built_fmus()
    ssp = write_ssp(System("Loop", [Component("int", fmus["Integrator"]),
                                    Component("g", fmus["Gain"])],
                           [Connection("int.x", "g.u"), Connection("g.y", "int.u")],
                           {"base": {"int.x0": 1.0, "g.k": -0.5}}, stop_time=1.0),
                    tmp_path / "Loop.ssp")
    with zipfile.ZipFile(ssp) as z:
        z.extractall(tmp_path / "Loop")
    return tmp_path / "Loop"


def edit(folder, old, new, file="SystemStructure.ssd"):
    path = folder / file
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def run(folder, **options):
    """simulate_system on the folder; returns (int.x, the warning lines)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        data = simulate_system(folder, 1.0, H, **options)
    return data["int.x"], [str(w.message) for w in caught]


@pytest.mark.parametrize("children", [
    '<ssd:ConnectionGeometry pointsX="10 20" pointsY="5 5" />',
    '<ssc:Annotations><ssc:Annotation type="com.example.layout"><x y="1" /></ssc:Annotation>'
    '</ssc:Annotations>',
    '<ssd:Annotations><ssc:Annotation type="com.example.tool" /></ssd:Annotations>',
    '<ssd:ConnectionGeometry pointsX="1" pointsY="2" /><ssc:Annotations />',
])
def test_geometry_and_annotations_on_a_connection_are_accepted(folder, children):
    edit(folder, LINK, LINK.replace(" />", f">{children}</ssd:Connection>"))
    x, lines = run(folder)
    assert lines == []
    assert np.allclose(x, 0.95 ** STEPS, rtol=1e-14, atol=0)


@pytest.mark.parametrize("transformation", [
    '<ssc:LinearTransformation factor="2" offset="0" />',
    '<ssc:IntegerMappingTransformation><ssc:MapEntry source="1" target="2" />'
    '</ssc:IntegerMappingTransformation>',
])
def test_a_transformation_is_still_refused(folder, transformation):
    edit(folder, LINK, LINK.replace(" />", f"><ssd:ConnectionGeometry pointsX='1' pointsY='1' />"
                                           f"{transformation}</ssd:Connection>"))
    with pytest.raises(CoSimulationError) as info:
        simulate_system(folder, 1.0, H)
    assert str(info.value) == ("Loop: connection int.x -> g.u has a transformation, "
                               "not supported")


def test_every_binding_of_the_ssd_applies_whatever_its_set_is_named(folder):
    """SSP 1.0 section 5: all bindings of one .ssd apply; sets of different
    names on different components are one parameter set, the .ssd's."""
    edit(folder, 'name="base"', 'name="tuned"', file="resources/base/g.ssv")
    x, lines = run(folder)
    assert lines == []
    assert np.allclose(x, 0.95 ** STEPS, rtol=1e-14, atol=0)
    assert list(read_ssp(folder).parameter_sets) == ["SystemStructure"]


def test_a_parameter_mapping_is_reported_not_supported(folder):
    edit(folder, G_BINDING, G_BINDING.replace(
        " />", '><ssd:ParameterMapping source="resources/map.ssm" /></ssd:ParameterBinding>'))
    x, lines = run(folder)
    assert lines == ["Loop: g (resources/base/g.ssv): ssd:ParameterMapping is not supported "
                     "(ignored): the values are applied by their own names"]
    assert np.allclose(x, 0.95 ** STEPS, rtol=1e-14, atol=0)


def test_units_are_reported_not_supported(folder):
    edit(folder, "<ssc:Real />", '<ssc:Real unit="m" />')
    edit(folder, G_VALUE, '<ssv:Real value="-0.5" unit="1/s" />', file="resources/base/g.ssv")
    x, lines = run(folder)
    assert lines == ["Loop: units are not supported (ignored): values and connections are used "
                     "as written, without conversion",
                     "Loop: g (resources/base/g.ssv): units are not supported (ignored): the "
                     "values are used as written, without conversion"]
    assert np.allclose(x, 0.95 ** STEPS, rtol=1e-14, atol=0)


def test_an_enumeration_value_is_read_like_an_integer(folder):
    edit(folder, G_VALUE, '<ssv:Enumeration value="3" />', file="resources/base/g.ssv")
    value = read_ssp(folder).parameter_sets["base"]["g.k"]
    assert value == 3 and type(value) is int
    edit(folder, '<ssv:Enumeration value="3" />', '<ssv:Enumeration value="Red" />',
         file="resources/base/g.ssv")
    with pytest.raises(CoSimulationError) as info:
        read_ssp(folder)
    assert str(info.value) == ("Loop: g (resources/base/g.ssv): parameter 'k': 'Red' is not an "
                               "Integer (a whole number in [-2147483648, 2147483647])")


@pytest.mark.parametrize("text,value", [("1E3", 1000.0), (" -0.25 ", -0.25), (".5", 0.5),
                                        ("+7.", 7.0), ("-INF", -math.inf), ("1e-320", 1e-320)])
def test_real_values_are_xs_double(folder, text, value):
    edit(folder, G_VALUE, f'<ssv:Real value="{text}" />', file="resources/base/g.ssv")
    assert read_ssp(folder).parameter_sets["base"]["g.k"] == value


@pytest.mark.parametrize("text", ["1_000", "\u0661\u0662", "\uff11", "0x10", "1e", "", "infinity",
                                  "nan", "inf", "1.5.2", "1,5"])
def test_real_values_that_are_not_xs_double_are_refused(folder, text):
    edit(folder, G_VALUE, f'<ssv:Real value="{text}" />', file="resources/base/g.ssv")
    with pytest.raises(CoSimulationError) as info:
        read_ssp(folder)
    assert str(info.value) == (f"Loop: g (resources/base/g.ssv): parameter 'k': '{text}' is not "
                               f"a valid Real")


@pytest.mark.parametrize("text,value", [("+7", 7), (" -3 ", -3), ("2147483647", 2**31 - 1),
                                        ("-2147483648", -2**31)])
def test_integer_values_are_xs_int(folder, text, value):
    edit(folder, G_VALUE, f'<ssv:Integer value="{text}" />', file="resources/base/g.ssv")
    assert read_ssp(folder).parameter_sets["base"]["g.k"] == value


@pytest.mark.parametrize("text", ["1e300", "4294967297", "2147483648", "1.0", "1_0", "\u0663",
                                  "inf", ""])
def test_integer_values_that_are_not_xs_int_are_refused(folder, text):
    edit(folder, G_VALUE, f'<ssv:Integer value="{text}" />', file="resources/base/g.ssv")
    with pytest.raises(CoSimulationError) as info:
        read_ssp(folder)
    assert str(info.value) == (f"Loop: g (resources/base/g.ssv): parameter 'k': '{text}' is not "
                               f"an Integer (a whole number in [-2147483648, 2147483647])")
