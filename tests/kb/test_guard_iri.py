"""The nesting scan reads a full IRI holding ``#`` after an operator as one IRI (no comment), so
queries with many such FILTERs are not over-counted; where ``<`` can still be "less than" (after
an operand, an escaped local name included) the comment reading is still followed."""

from __future__ import annotations

from bt_robot.kb.guard import nesting_depth
from bt_robot.kb.safety import MAX_NESTING, check_text_limits

XSD_INT = "<http://www.w3.org/2001/XMLSchema#integer>"


def _many_filters(n: int) -> str:
    lines = [f'{{ ?s ?p ?o FILTER(?o = <http://x/y#z{i}> || ?o > "1"^^{XSD_INT}) }}' for i in range(n)]
    return "SELECT * WHERE {\n" + "\n".join(lines) + "\n}"


def test_iris_with_a_hash_inside_filters_are_not_over_counted():
    text = _many_filters(100)
    assert nesting_depth(text)[0] == 3  # the query's real depth: WHERE { { FILTER(
    check_text_limits(text)  # was refused: each line's '#' read as a comment left its ')' and '}' open


def test_less_than_after_an_operand_still_follows_the_comment_reading():
    for operand in ("?x", "ex:a", "bt:a\\(", "1", "')'", "<urn:a>", "ex:f()"):
        # '(OP<a:b#c>0)' read as less-than then a comment leaves its '(' open on every line: a parser
        # reading it so nests a function call per line ('a:b(' ...), so the scan must count that reading
        text = "SELECT * WHERE { FILTER(" + f"({operand}<a:b#c>0)\n" * (MAX_NESTING + 5) + "1) }"
        assert nesting_depth(text)[0] > MAX_NESTING, operand
