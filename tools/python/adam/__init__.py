"""adam: aeroservoelastic analysis as numpy arrays.

    import adam
    deck = adam.Deck("models/hodges_pierce/hodges_pierce.yaml")
    flutter = deck.flutter()          # root loci of every fit, p-k, crossings
    history = deck.simulate("below_flutter")
    history["t"], history["x"], history["y"]

The numbers are those of `adam run` on the same deck (the module calls the job's own steps).
"""
from ._adam import Deck, InputError, NumericalError, __version__, simulate

__all__ = ["Deck", "InputError", "NumericalError", "__version__", "simulate"]
