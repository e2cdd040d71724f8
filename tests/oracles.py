"""The joint lists of ../shared/reference/hrc_model_set.md §2.2, as test oracles.

Each object maps to the brackets of its design: (bracket type, the set of
(component, attach point, slot) it holds). Component names are the layout's names in
tasks/*.yaml; §2.2's ``corner_i`` / ``top_end`` / ``left_end`` are translated to the
documented attach points (panel corners by compass, dowel ``bottom``/``top``).
"""

from __future__ import annotations

Joint = tuple[str, frozenset[tuple[str, str, str]]]

CORNERS = ("ne", "nw", "sw", "se")


def table() -> list[Joint]:
    """F_i.socket <- D_i.bottom_end; T_i.socket <- D_i.top_end; T_i.slot90 <- P.corner_i."""
    out: list[Joint] = []
    for i, c in enumerate(CORNERS, 1):
        out.append(("F", frozenset({(f"D_{i}", "bottom", "socket")})))
        out.append(("T", frozenset({(f"D_{i}", "top", "socket"), ("P", f"corner_{c}", "corner")})))
    return out


def shelf() -> list[Joint]:
    """Per column F_i - D_low_i - S90_i - D_up_i - T_i."""
    out: list[Joint] = []
    for i, c in enumerate(CORNERS, 1):
        out.append(("F", frozenset({(f"D_low_{i}", "bottom", "socket")})))
        out.append(
            (
                "S90",
                frozenset(
                    {
                        (f"D_low_{i}", "top", "socket down"),
                        ("P_low", f"corner_{c}", "corner"),
                        (f"D_up_{i}", "bottom", "socket up"),
                    }
                ),
            )
        )
        out.append(
            ("T", frozenset({(f"D_up_{i}", "top", "socket"), ("P_top", f"corner_{c}", "corner")}))
        )
    return out


def chair() -> list[Joint]:
    """Legs FL, FR (T), BL (CL), BR (CR); uprights U_L, U_R; rail R; back B (CB_L, CB_R)."""
    seat = {"FL": "corner_nw", "FR": "corner_ne", "BL": "corner_sw", "BR": "corner_se"}
    out: list[Joint] = [("F", frozenset({(f"L_{k}", "bottom", "socket")})) for k in seat]
    out.append(("T", frozenset({("L_FL", "top", "socket"), ("S", seat["FL"], "corner")})))
    out.append(("T", frozenset({("L_FR", "top", "socket"), ("S", seat["FR"], "corner")})))
    out.append(
        (
            "CL",
            frozenset(
                {
                    ("L_BL", "top", "socket down"),
                    ("S", seat["BL"], "corner"),
                    ("U_L", "bottom", "socket up"),
                }
            ),
        )
    )
    out.append(
        (
            "CR",
            frozenset(
                {
                    ("L_BR", "top", "socket down"),
                    ("S", seat["BR"], "corner"),
                    ("U_R", "bottom", "socket up"),
                }
            ),
        )
    )
    # The rail's bottom end is its left end (it lies along x); B's top-left corner is corner_nw.
    out.append(
        (
            "CB",
            frozenset(
                {
                    ("U_L", "top", "socket down"),
                    ("R", "bottom", "socket side"),
                    ("B", "corner_nw", "corner"),
                }
            ),
        )
    )
    out.append(
        (
            "CB",
            frozenset(
                {
                    ("U_R", "top", "socket down"),
                    ("R", "top", "socket side"),
                    ("B", "corner_ne", "corner"),
                }
            ),
        )
    )
    return out


def console() -> list[Joint]:
    """Eight columns F - D1 - (S90|S180) - D2 - S90 - D3 - (T|T180), three levels of panels.

    Tower panels: the left ones unrotated (outer corners nw/sw, inner ne/se); the right
    ones turned 180 degrees about z, so their local nw/sw are outer too. The middle span
    holds the inner columns' 180-degree brackets at its four corners.
    """
    out: list[Joint] = []
    # (side, row) -> (tower panel's corner at the outer column, at the inner column, span corner)
    corners = {
        ("left", "n"): ("corner_nw", "corner_ne", "corner_nw"),
        ("left", "s"): ("corner_sw", "corner_se", "corner_sw"),
        ("right", "n"): ("corner_sw", "corner_se", "corner_ne"),
        ("right", "s"): ("corner_nw", "corner_ne", "corner_se"),
    }
    for (side, row), (outer_c, inner_c, span_c) in corners.items():
        d = f"D_{side}_outer_{row}"
        out.append(("F", frozenset({(f"{d}_1", "bottom", "socket")})))
        out.append(
            (
                "S90",
                frozenset(
                    {
                        (f"{d}_1", "top", "socket down"),
                        (f"{d}_2", "bottom", "socket up"),
                        (f"P_bottom_{side}", outer_c, "corner"),
                    }
                ),
            )
        )
        out.append(
            (
                "S90",
                frozenset(
                    {
                        (f"{d}_2", "top", "socket down"),
                        (f"{d}_3", "bottom", "socket up"),
                        (f"P_middle_{side}", outer_c, "corner"),
                    }
                ),
            )
        )
        out.append(
            ("T", frozenset({(f"{d}_3", "top", "socket"), (f"P_top_{side}", outer_c, "corner")}))
        )
        d = f"D_{side}_inner_{row}"
        out.append(("F", frozenset({(f"{d}_1", "bottom", "socket")})))
        out.append(
            (
                "S180",
                frozenset(
                    {
                        (f"{d}_1", "top", "socket down"),
                        (f"{d}_2", "bottom", "socket up"),
                        (f"P_bottom_{side}", inner_c, "edge"),
                        ("P_bottom_mid", span_c, "edge"),
                    }
                ),
            )
        )
        out.append(
            (
                "S90",
                frozenset(
                    {
                        (f"{d}_2", "top", "socket down"),
                        (f"{d}_3", "bottom", "socket up"),
                        (f"P_middle_{side}", inner_c, "corner"),
                    }
                ),
            )
        )
        out.append(
            (
                "T180",
                frozenset(
                    {
                        (f"{d}_3", "top", "socket"),
                        (f"P_top_{side}", inner_c, "edge"),
                        ("P_top_mid", span_c, "edge"),
                    }
                ),
            )
        )
    return out


ORACLES = {"table": table, "shelf": shelf, "chair": chair, "console": console}
