// Builds materials and textures from pbrt-v4 "Material"/"MakeNamedMaterial" and "Texture"
// directives (parameters documented at the top of material_factory.cpp).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "materials/material.h"
#include "materials/texture.h"
#include "scene/params.h"
#include "scene/scene_desc.h"

namespace tessera {

/// pbrt-v4 keeps float and spectrum textures in separate namespaces: a parameter that takes a
/// float texture (roughness, amount, scale, …) names one of the float textures.
enum class TextureKind { kSpectrum, kFloat };

/// Resolves a "texture" parameter's value (a texture name) to the texture of that kind it
/// names (float textures are grey spectrum textures); throws SceneError at `where` (or returns
/// nullptr, which the factory reports there) when there is none. Supplied by the scene builder.
using TextureLookup = std::function<SpectrumTexturePtr(const std::string& name, const FileLoc& where,
                                                       TextureKind kind)>;

/// The material `type` with parameters `params` ("diffuse", "dielectric", "conductor",
/// "coateddiffuse", "coatedconductor").
/// Throws SceneError: at `loc` for an unknown or unsupported type (listing the supported ones),
/// at the parameter for a bad value. Marks every parameter it reads as used. Single-threaded
/// (ParamDict lookups write use flags); the returned material is immutable and thread-safe.
MaterialPtr make_material(const std::string& type, const ParamDict& params,
                          const TextureLookup& textures, const FileLoc& loc);

/// A spectrum texture for a Texture directive of class "constant", "checkerboard", "imagemap",
/// "scale", "mix" or "bilerp" (value_type "spectrum" or "float"; a float texture becomes a grey
/// spectrum).
/// `textures` resolves nested "texture tex1/tex2" references (may be empty: then they are an
/// error); `type` says how rgb values become spectra (albedo: clamped/validated to [0, 1]).
/// Image files are read relative to the directory of the file that holds "filename".
/// Throws SceneError at tex.loc or the offending parameter.
SpectrumTexturePtr make_spectrum_texture(const TextureEntity& tex,
                                         const TextureLookup& textures = {},
                                         SpectrumType type = SpectrumType::kAlbedo);

/// pbrt-v4 "mix" of materials a and b (the two "string materials", which the scene builder
/// resolves): float|texture amount (0.5) is the probability of b, one material chosen per
/// intersection from a hash of (p, wo). Throws SceneError at a bad "amount".
MaterialPtr make_mix_material(const ParamDict& params, const TextureLookup& textures, MaterialPtr a,
                              MaterialPtr b);

/// Material types make_material accepts (for messages and docs; "mix" goes through
/// make_mix_material).
std::vector<std::string> supported_material_types();

}  // namespace tessera
