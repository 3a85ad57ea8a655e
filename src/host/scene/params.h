// Parameter lists of the pbrt-v4 format: `"type name" value` or `"type name" [ value ... ]`.
//
// Parsing checks everything that depends only on the declaration (known type, value kinds and
// counts, integers written as integers, numbers in float range). Lookups by the directive check
// the type it expects; afterwards checkAllUsed() turns any parameter the directive did not ask
// for into an error, as pbrt-v4 does.
#pragma once

#include "scene/scene.h"
#include "scene/tokenizer.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

namespace kettle {

enum class ParamType {
    Bool, Integer, Float, Point2, Vector2, Point3, Vector3, Normal, Rgb, Spectrum, Blackbody, String,
    Texture  // the name of a texture (one string)
};

// What a spectrum describes, which decides its valid range (pbrt-v4's SpectrumType).
enum class SpectrumUse {
    Albedo,      // reflectance: every value in [0, 1]
    Unbounded,   // e.g. conductor eta and k: any value >= 0
    Illuminant,  // light emission: any value >= 0
};

struct Param {
    ParamType type = ParamType::Float;
    std::string typeName;  // as written, for messages
    std::string name;
    SourceLoc loc;         // the "type name" declaration

    // Values: numbers for the numeric types (integers are stored exactly) and for a spectrum
    // given as lambda/value pairs; strings for string, texture and a named spectrum; bools for
    // bool.
    std::vector<double> numbers;
    std::vector<std::string> strings;
    std::vector<uint8_t> bools;

    // Where each value was written (in the order given, in loc.file), so errors can point at
    // the value itself.
    std::vector<int> valueLine, valueCol;

    bool used = false;

    size_t valueCount() const { return valueLine.size(); }
    SourceLoc valueLoc(size_t i) const;
};

// Name of a type as it reads in messages ("float", "point3", ...).
const char* paramTypeName(ParamType type);

class ParamList {
public:
    // `context` names the directive in messages, e.g. `Material "conductor"`.
    explicit ParamList(std::string context = "") : context_(std::move(context)) {}

    // Reads parameters from `tokens` for as long as the next token is a string.
    static ParamList parse(TokenStream& tokens, const std::string& context);

    const std::string& context() const { return context_; }
    const std::vector<Param>& params() const { return params_; }
    void add(Param p) { params_.push_back(std::move(p)); }

    // Typed lookups. A parameter of this name but another type is an error, as is more than one
    // value for the single-value getters. Each marks the parameter used.
    std::optional<float> getFloat(const std::string& name);
    float getFloat(const std::string& name, float def) { return getFloat(name).value_or(def); }
    std::optional<int> getInt(const std::string& name);
    int getInt(const std::string& name, int def) { return getInt(name).value_or(def); }
    std::optional<bool> getBool(const std::string& name);
    bool getBool(const std::string& name, bool def) { return getBool(name).value_or(def); }
    std::optional<std::string> getString(const std::string& name);
    std::string getString(const std::string& name, const std::string& def) {
        return getString(name).value_or(def);
    }
    std::optional<glm::vec3> getPoint3(const std::string& name);
    // A `texture` parameter: the texture's name.
    std::optional<std::string> getTexture(const std::string& name);
    // A spectrum given as `rgb`, `spectrum` (named or lambda/value pairs) or `blackbody`.
    std::optional<glm::vec3> getSpectrum(const std::string& name, SpectrumUse use);
    // Whole arrays (mesh data): the parameter if present, checked to be `type`.
    const Param* getArray(const std::string& name, ParamType type);

    // The parameter of this name, if given (does not mark it used).
    const Param* find(const std::string& name) const;
    bool has(const std::string& name) const { return find(name) != nullptr; }

    // Fails with `message` at the parameter if it was given (for parameters we know but refuse).
    void reject(const std::string& name, const std::string& message) const;
    // Throws at the declaration of `name` (which must have been given).
    [[noreturn]] void fail(const std::string& name, const std::string& message) const;
    // Throws for the first parameter no lookup asked for: `unknown parameter "x" for <context>`.
    void checkAllUsed() const;

    // `parameter "name" of <context>`, the subject of most messages.
    std::string describe(const Param& p) const;

private:
    Param* lookup(const std::string& name, std::initializer_list<ParamType> types, const char* expected);
    void requireSingle(const Param& p, size_t perItem) const;

    std::string context_;
    std::vector<Param> params_;
};

}  // namespace kettle
