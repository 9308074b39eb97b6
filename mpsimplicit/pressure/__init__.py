"""Pressure models. ``implicit``: the semi-implicit PPE of Koshizuka & Oka (1996)."""
