"""The Literal Interpretation (LI) baseline (paper section 4.3; DESIGN 4.5).

Keyword-based sub-goal detection per sentence (the first sub-goal keyword of each sentence, with the
hand-written lexicon), mention order as execution order, task = the last sub-goal's task
("drill -> clean" is a clean task), MES only as literally stated (exact lexicon matches of loc, tool
and req; an action sequence only when the sentence names at least two of the sub-goal's actions), no
filling and no inferred steps. Its executability uses the same hard checks as exePlan and uniform
formula weights (LI has no learned model), so its plans are executable only when the text states a
complete MES for every step and the steps can run in the world.

Examples
--------
>>> p = LiteralPlanner().plan("Drill a hole at the center with the driller. Then clean the dust.", id="x")
>>> p.task, p.subgoals, p.executable
('clean', ('DrillHole', 'CleanSpot'), False)
>>> p.mentioned_mes
(('DrillHole', 'loc', 'center'), ('DrillHole', 'tool', 'driller'))
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from exeplan import __version__
from exeplan.collection.sentences import split_sentences
from exeplan.planning.executability import assess
from exeplan.plans import MES, Plan, Step, Triple
from exeplan.vocabulary import ACTIONS_FOR, LEXICON, TASK_OF_SUBGOAL, TOOLS_FOR, formulas_of, words
from exeplan.world import World

_ACT_WORDS = {"place": {"place", "put", "position"}, "sweep": {"sweep", "clean", "wipe", "rub"},
              "drill": {"drill"}, "install": {"install"}, "leave": {"leave", "retract"},
              "take screw": {"take", "grab", "pick"}}


@dataclass(frozen=True, slots=True)
class LiteralPlanner:
    """The LI baseline planner (module docstring). Same ``plan`` signature as :class:`Planner`."""

    method: str = "literal"

    def plan(self, text: str, world: World | Mapping[str, Any] | None = None, id: str = "") -> Plan:
        w = world if isinstance(world, World) else World.from_json(world)
        subgoals: list[str] = []
        steps: list[Step] = []
        triples: list[Triple] = []
        for sentence in split_sentences(text):
            toks = words(sentence)
            kws = LEXICON.find("subgoal", toks)
            if not kws:
                continue
            sg = kws[0].value
            subgoals.append(sg)
            spots = LEXICON.find("spot", toks)
            tools = [m.value for m in LEXICON.find("tool", toks) if m.value in TOOLS_FOR[sg]]
            reqs = list(dict.fromkeys(m.value for m in LEXICON.find("req", toks)))
            acts = [a for a in ACTIONS_FOR[sg] if _ACT_WORDS[a] & set(toks)]
            mes = MES(loc=spots[0].value if spots else None, tool=tools[0] if tools else None,
                      act=tuple(acts) if len(acts) >= 2 else (), req=tuple(reqs))
            stated = tuple(t for t, v in (("loc", mes.loc), ("act", mes.act), ("tool", mes.tool),
                                          ("req", mes.req)) if v)
            steps.append(Step(sg, "instructed", mes, stated=stated))
            if mes.loc:
                triples.append((sg, "loc", mes.loc))
            if mes.tool:
                triples.append((sg, "tool", mes.tool))
            triples.extend((sg, "req", r) for r in mes.req)
        task = TASK_OF_SUBGOAL[subgoals[-1]] if subgoals else None
        a = assess(task, steps, w, weights=None)
        return Plan(id=id, method=self.method, task=task, subgoals=tuple(subgoals),
                    formulas=tuple(formulas_of(subgoals)), mentioned_mes=tuple(dict.fromkeys(triples)),
                    steps=tuple(steps), executability=a.score, executable=a.executable, notice=a.notice,
                    world=w, provenance=(("exeplan", __version__),))  # reads words: no parser model
