"""Feature spaces on the paper's own examples (Fig. 2, Fig. 3, Table 4) and the detector."""

from __future__ import annotations

import json

import numpy as np
import pytest
from annotation_corpus import flat

from exeplan.annotation.detector import SubgoalDetector
from exeplan.annotation.features import (
    FEATURE_NAMES,
    UnitVectorizer,
    candidate_subgoal,
    nontc_features,
    tc_features,
)
from exeplan.annotation.parsing import Parser


@pytest.fixture(scope="module")
def corpus(parser: Parser) -> tuple[list, list[str]]:
    return flat(parser)


def units_of(parser: Parser, text: str) -> list:
    return list(parser.parse_instructions([text])[0].units)


def test_fig3_clean_features(parser: Parser) -> None:
    # "Drill a hole at the board center. Then clean the dust with the brush." (section 3.1, Fig. 3):
    # {KW: clean, pos: VB, KWD: clean+dust, posD: dobj(VB+NN), preSubg: (drill), context: (dust, brush)}
    units = units_of(parser, "Drill a hole at the board center. Then clean the dust with the brush.")
    f = tc_features(units[1], units, 1)
    for name in ("KW=clean", "pos=VB", "KWD=clean+dust", "posD=dobj(VB+NN)", "preSubg=drill",
                 "context=dust", "context=brush", "nextSubg=none", "preW=then", "nextN=dust"):
        assert name in f, name
    first = tc_features(units[0], units, 0)
    assert "nextSubg=clean" in first and "KW=drill" in first and "preSubg=none" in first


def test_fig2_basic_features(parser: Parser) -> None:
    units = units_of(parser, "Drill a hole. Then clean the dust with a brush.")
    f = tc_features(units[0], units, 0)
    assert {"w=drill", "w=hole", "pos=VB", "pos=NN", "wd=drill+hole", "posd=dobj(VB+NN)",
            "posd=det(NN+DT)"} <= set(f)
    # Every feature type has a readable name (the labels of the paper's Fig. 7).
    assert {k.split("=", 1)[0] for k in f} <= set(FEATURE_NAMES)


def test_keyword_modifiers(parser: Parser) -> None:
    neg = tc_features(units_of(parser, "Don't clean the spot.")[0])
    assert "KWneg=clean" in neg
    missing = tc_features(units_of(parser, "Eh, the drill is missing.")[0])
    assert {"KWD=miss+drill", "posD=nsubj(VBG+NN)", "KWrole=subject"} <= set(missing)
    modal = tc_features(units_of(parser, "First I will install a drill on your arm.")[0])
    assert {"KWmodal=will", "KWmodal=i+will", "KWsubj=i", "NND=install+drill", "NND=install+on+arm"} <= set(modal)
    after = tc_features(units_of(parser, "After drilling, clean the dust.")[0])
    assert "KWafter=after+drill" in after
    past = tc_features(units_of(parser, "I have drilled the hole.")[0])
    assert "KWpast=drill" in past
    tools = tc_features(units_of(parser, "Wait, I need to remove the tools on the surface.")[-1])
    assert {"KW=remove", "KWD=remove+tool", "context=tool", "context=surface"} <= set(tools)
    # The parser attaches "on the surface" to "remove" or to "tools"; the noun dependency follows it.
    assert {"NND=tool+on+surface", "NND=remove+on+surface"} & set(tools)


def test_normalised_keywords_share_a_feature(parser: Parser) -> None:
    forms = ["Drilling the hole now.", "He drills a hole.", "Drill a hole.", "I drilled a hole."]
    assert all("KW=drill" in tc_features(units_of(parser, t)[0]) for t in forms)


def test_nontc_is_keywords_and_pos_only(parser: Parser) -> None:
    u = units_of(parser, "Remove the dust in middle with a brush.")[0]
    assert nontc_features(u) == {"KW=remove": 1.0, "KW=dust": 1.0, "KWpos=remove/VB": 1.0, "KWpos=dust/NN": 1.0}
    assert nontc_features(units_of(parser, "Thank you.")[0]) == {"KW=none": 1.0}


def test_candidate_subgoal(parser: Parser) -> None:
    assert candidate_subgoal(units_of(parser, "Then install a screw at the created hole.")[0]) == "InstallScrew"
    assert candidate_subgoal(units_of(parser, "Thanks a lot.")[0]) is None


def test_vectorizer_uses_instruction_context(parser: Parser) -> None:
    units = units_of(parser, "Drill a hole. Then clean the dust.")
    v = UnitVectorizer("tc").fit(units)
    names = list(v.get_feature_names_out())
    X = v.transform(units).toarray()
    assert X[1, names.index("preSubg=drill")] == 1 and X[0, names.index("nextSubg=clean")] == 1
    # Alone, the second unit has no previous sub-goal.
    assert v.transform([units[1]]).toarray()[0, names.index("preSubg=drill")] == 0


TABLE4 = [
    ("Remove the dust in middle with a brush.", "CleanSpot"),
    ("Wait, I need to remove the tools on the surface.", None),
    ("At the bottom-right corner drill a hole.", "DrillHole"),
    ("Eh, the drill is missing.", None),
    ("Then install a screw at the created hole.", "InstallScrew"),
    ("First I will install a drill on your arm.", None),
]


@pytest.mark.parametrize(("text", "subgoal"), TABLE4)
def test_table4_examples_with_a_fixture_detector(parser: Parser, corpus: tuple[list, list[str]],
                                                 text: str, subgoal: str | None) -> None:
    det = SubgoalDetector("svm", "tc").fit(*corpus)
    found = [lab for lab in det.predict(units_of(parser, text)) if lab != "Other"]
    assert found == ([subgoal] if subgoal else [])


@pytest.mark.parametrize("classifier", ["svm", "nb"])
@pytest.mark.parametrize("features", ["tc", "nontc"])
def test_detector_fit_predict_save_load(tmp_path, corpus: tuple[list, list[str]], classifier: str,
                                        features: str) -> None:
    units, labels = corpus
    det = SubgoalDetector(classifier, features).fit(units, labels)
    assert set(det.classes_) == {"CleanSpot", "DrillHole", "InstallScrew", "Other"}
    pred = det.predict(units)
    assert np.mean(np.array(pred) == np.array(labels)) > 0.85
    path = det.save(tmp_path / "det.json")
    assert json.loads(path.read_text())["format"].startswith("exeplan.subgoal-detector")
    again = SubgoalDetector.load(path)
    assert again.predict(units) == pred
    np.testing.assert_allclose(again.decision_function(units), det.decision_function(units))
    top = det.top_features("DrillHole", k=5)
    assert len(top) == 5 and top[0][1] >= top[-1][1]


def test_top_features_are_sensible(corpus: tuple[list, list[str]]) -> None:
    det = SubgoalDetector().fit(*corpus)
    names = [n for n, _ in det.top_features("DrillHole", k=20)]
    assert any(n in names for n in ("KW=drill", "w=drill", "KWpos=drill/VB"))
    assert SubgoalDetector.feature_type("KWD=clean+dust") == "keyword dependency"


def test_load_refuses_other_files(tmp_path) -> None:
    p = tmp_path / "x.json"
    p.write_text(json.dumps({"format": "something else"}))
    with pytest.raises(ValueError, match="not a sub-goal detector"):
        SubgoalDetector.load(p)


def test_naive_bayes_is_linear_and_counts_absent_features() -> None:
    import scipy.sparse as sp

    from exeplan.annotation.detector import linear_parameters, make_classifier

    # Feature 0 is in every A and no B; feature 1 is in half of each (it says nothing).
    X = sp.csr_matrix(np.array([[1, 1], [1, 0], [1, 1], [1, 0], [0, 1], [0, 0], [0, 1], [0, 0]], dtype=float))
    y = np.array(["A"] * 4 + ["B"] * 4)
    model = make_classifier("nb", alpha=0.1).fit(X, y)
    W, b = linear_parameters(model, 2)
    Z = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    np.testing.assert_allclose(Z @ W.T + b, model.predict_joint_log_proba(Z))
    # A sample without feature 0 is a B: its absence is the evidence (a multinomial model, which
    # reads only the features present, would call the empty sample a tie).
    assert list(model.predict(Z)) == ["A", "B", "B"]
