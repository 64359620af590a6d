"""Reading test data: units to SI, frequency columns, sets, the pyvisco layout."""

import math

import pytest

from vedamp.errors import InputError
from vedamp.fitting import parse_data


def test_units_to_si_and_sets_without_a_set_column():
    text = ("\ufeffomega, G_stor , G_loss,T\nrad/s, kPa, GPa, K\n"
            "1.0, 2.0, 3.0, 293.15\n2.0, 4.0, 5.0, 293.35\n1.0, 6.0, 7.0, 303.15\n")
    d = parse_data(text, "x.csv")
    assert d.kind == "G" and d.unit == "Pa"
    assert d.omega.tolist() == [1.0, 2.0, 1.0]
    assert d.storage.tolist() == [2e3, 4e3, 6e3] and d.loss.tolist() == [3e9, 5e9, 7e9]
    assert d.temperature == pytest.approx([20.0, 20.2, 30.0])
    assert d.set_index.tolist() == [0, 0, 1] and d.set_temperature == pytest.approx([20.1, 30.0])


def test_hertz_and_stiffness_and_set_column():
    text = "f,K_stor,K_loss,T,Set\nHz,MN/m,kN/m,C,-\n1,1,1,40,7\n1,2,2,10,3\n"
    d = parse_data(text)
    assert d.omega == pytest.approx([2 * math.pi] * 2)
    assert d.storage.tolist() == [1e6, 2e6] and d.loss.tolist() == [1e3, 2e3]
    assert d.set_index.tolist() == [1, 0]  # sets ordered by temperature
    pad = parse_data(text.replace("K_", "G_").replace("MN/m,kN/m", "MPa,kPa")).as_stiffness(0.02, 0.01)
    assert pad.unit == "N/m" and pad.storage.tolist() == [2e6, 4e6]  # k = G A / h


@pytest.mark.parametrize("text, needle", [
    ("f,omega,E_stor,E_loss,T\nHz,rad/s,Pa,Pa,C\n1,1,1,1,1\n", "exactly one frequency column"),
    ("f,E_stor,G_loss,T\nHz,Pa,Pa,C\n1,1,1,1\n", "one pair of modulus columns"),
    ("f,E_stor,E_loss\nHz,Pa,Pa\n1,1,1\n", "temperature column T"),
    ("f,E_stor,E_loss,T\nHz,Pa,Pa,F\n1,1,1,1\n", "column T: unknown unit 'F'"),
    ("f,E_stor,E_loss,T\nrad/s,Pa,Pa,C\n1,1,1,1\n", "column f: unknown unit 'rad/s'"),
    ("f,E_stor,E_loss,T\nHz,Pa,Pa,C\n1,1,1\n", "row 3 has 3 fields"),
    ("f,E_stor,E_loss,T\nHz,Pa,Pa,C\n1,1,inf,1\n", "is not finite"),
    ("f,E_stor,E_loss,T\nHz,Pa,Pa,C\n0,1,1,1\n", "frequency must be positive"),
    ("f,E_stor,E_loss,T\nHz,Pa,Pa,C\n", "no data rows"),
    ("f,E_stor,E_loss,T\nHz,Pa,Pa,C\n1,1,1,-300\n", "below absolute zero"),
])
def test_mistakes_name_the_problem(text, needle):
    with pytest.raises(InputError, match=needle):
        parse_data(text, "d.csv")
