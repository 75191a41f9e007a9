"""``ridequal vehicle contact``: equivalent conicity per amplitude (EN 15302 Annex B) of the vehicle's profiles.

Checks: the JSON shape; the values are those of the contact pre-processor for the same pair
(ridequal.contact.contact_table, itself checked against the Manchester benchmark profiles in
tests/test_contact_tables.py); the flange-contact onset of new S1002/UIC60 1:40 lies in the 6–7 mm band
(vehicle.md §3: "flange contact from about 6–6.5 mm"; 6.7 mm measured here); bad amplitudes are exit 2.
"""

import json

import numpy as np

from ridequal.cli.main import main
from ridequal.contact import contact_table


def test_contact_json_matches_the_preprocessor(capsys):
    assert main(["vehicle", "contact", "--amplitudes", "2,3,4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    (pair,) = d["profile_pairs"]
    assert pair["wheelsets"] == ["wheelset1", "wheelset2", "wheelset3", "wheelset4"]
    assert (pair["wheel"], pair["rail"]) == ("S1002", "UIC60")
    ref = contact_table("S1002", "UIC60", gauge=1.435, back_to_back=1.360, r0=0.46, inclination=1 / 40)
    np.testing.assert_allclose([pair["conicity"][k] for k in ("2mm", "3mm", "4mm")],
                               ref.conicity([0.002, 0.003, 0.004]), rtol=1e-12)
    assert 0.10 < pair["conicity"]["3mm"] < 0.30  # plausibility for new S1002/UIC60 1:40 (docs/contact.md)
    assert 0.006 <= pair["flange_onset"] <= 0.007


def test_contact_bad_amplitudes_is_usage_error(capsys):
    assert main(["vehicle", "contact", "--amplitudes", "0,3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("Error: ") and "--amplitudes" in err[0]
