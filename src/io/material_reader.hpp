#pragma once
// The one reader of a material table, for scenes ([[materials]]) and protocols ([material]):
// the same keys, units, defaults and messages everywhere (docs/scene-reference.md).
#include "contact/contact_properties.hpp"
#include "io/toml_reader.hpp"
#include "model/material.hpp"

namespace grainlab {

// `defaults`: the value of every key that is left out (nullptr: name, density, shear_modulus
// (Hertz–Mindlin) and friction are required).
Material read_material(TableReader& t, ContactLaw law, const Material* defaults = nullptr);

}  // namespace grainlab
