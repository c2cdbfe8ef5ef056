#pragma once
// Writes a model deck (docs/input-format.md) that ReadDeck reads back to the same objects:
// every number is written with enough digits (at most 17) to round-trip bit for bit. Used by
// generators such as the typical-section tool.
#include <optional>
#include <string>
#include <vector>

#include "inputs/deck.h"
#include "models/aeroelastic_plant.h"

namespace adam {

// Writes the deck YAML to `path` and each aerodynamic table i as the CSV file
// "<deck stem>_gaf<i>.csv" next to it (format of ReadCsvAeroTable), referenced by a relative
// path. Structural matrices are written inline; all-zero optional matrices are left out (the
// reader fills zeros). Throws std::runtime_error when a file cannot be written.
void WriteDeck(const std::string& path, const AeroelasticPlant& plant,
               const std::vector<FitSpec>& fits, const std::optional<FlutterSpec>& flutter,
               const std::vector<SimulationSpec>& simulations, const OutputSpec& outputs);

// The same for a whole Deck (its path and text are not used).
void WriteDeck(const std::string& path, const Deck& deck);

}  // namespace adam
