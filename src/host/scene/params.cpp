#include "scene/params.h"

#include "scene/spectrum.h"

#include <cfloat>
#include <climits>
#include <cmath>

namespace kettle {

namespace {

struct TypeInfo {
    const char* name;
    ParamType type;
};

// Accepted spellings. "normal3" is an alias of pbrt-v4's "normal".
const TypeInfo kTypes[] = {
    {"bool", ParamType::Bool},         {"integer", ParamType::Integer},
    {"float", ParamType::Float},       {"point2", ParamType::Point2},
    {"vector2", ParamType::Vector2},   {"point3", ParamType::Point3},
    {"vector3", ParamType::Vector3},   {"normal", ParamType::Normal},
    {"normal3", ParamType::Normal},    {"rgb", ParamType::Rgb},
    {"spectrum", ParamType::Spectrum}, {"blackbody", ParamType::Blackbody},
    {"string", ParamType::String},     {"texture", ParamType::Texture},
};

bool isNumericType(ParamType t) {
    return t != ParamType::Bool && t != ParamType::String && t != ParamType::Spectrum && t != ParamType::Texture;
}

// Values per item for the numeric types.
size_t itemSize(ParamType t) {
    switch (t) {
    case ParamType::Point2:
    case ParamType::Vector2: return 2;
    case ParamType::Point3:
    case ParamType::Vector3:
    case ParamType::Normal:
    case ParamType::Rgb: return 3;
    default: return 1;
    }
}

[[noreturn]] void failAt(const Token& t, const std::string& message) { throw SceneError(t.loc(), message); }

}  // namespace

const char* paramTypeName(ParamType type) {
    for (const TypeInfo& t : kTypes)
        if (t.type == type) return t.name;
    return "?";
}

SourceLoc Param::valueLoc(size_t i) const {
    if (i >= valueLine.size()) return loc;
    return SourceLoc{loc.file, valueLine[i], valueCol[i]};
}

std::string ParamList::describe(const Param& p) const {
    return "parameter \"" + p.name + "\" of " + context_;
}

// --- Parsing -------------------------------------------------------------------------------------

ParamList ParamList::parse(TokenStream& tokens, const std::string& context) {
    ParamList list(context);
    while (const Token* peeked = tokens.peek()) {
        if (peeked->kind != Token::Kind::String) break;
        Token decl = *tokens.next();

        // The declaration: exactly two words, "type name".
        std::vector<std::string> words;
        size_t i = 0;
        const std::string& d = decl.text;
        while (i < d.size()) {
            while (i < d.size() && (d[i] == ' ' || d[i] == '\t')) ++i;
            size_t start = i;
            while (i < d.size() && d[i] != ' ' && d[i] != '\t') ++i;
            if (i > start) words.push_back(d.substr(start, i - start));
        }
        if (words.size() != 2)
            failAt(decl, "malformed parameter declaration \"" + d + "\" for " + context +
                             ": expected \"type name\"");

        Param p;
        p.typeName = words[0];
        p.name = words[1];
        p.loc = decl.loc();
        bool known = false;
        for (const TypeInfo& t : kTypes)
            if (p.typeName == t.name) {
                p.type = t.type;
                known = true;
            }
        if (!known)
            failAt(decl, "unknown parameter type \"" + p.typeName + "\" for parameter \"" + p.name +
                             "\" of " + context);
        const std::string subject = list.describe(p);
        for (const Param& q : list.params_)
            if (q.name == p.name) failAt(decl, subject + " is given more than once");

        // The values: one token, or any number of them in brackets.
        std::vector<Token> values;
        const Token* first = tokens.peek();
        if (!first) failAt(decl, "missing value for " + subject);
        if (first->kind == Token::Kind::LBracket) {
            Token open = *tokens.next();
            while (true) {
                std::optional<Token> t = tokens.next();
                if (!t) failAt(open, "unterminated \"[\" in " + subject);
                if (t->kind == Token::Kind::RBracket) break;
                if (t->kind == Token::Kind::LBracket) failAt(*t, "unexpected \"[\" inside the values of " + subject);
                values.push_back(std::move(*t));
            }
            if (values.empty()) failAt(open, subject + " has no values");
        } else if (first->kind == Token::Kind::RBracket) {
            failAt(*first, "unexpected \"]\": missing value for " + subject);
        } else if (first->kind == Token::Kind::Word && !looksNumeric(first->text) &&
                   first->text != "true" && first->text != "false") {
            // Most likely the next directive: the value was forgotten.
            failAt(*first, "missing value for " + subject + ", got " + first->describe());
        } else {
            values.push_back(*tokens.next());
        }

        // Decide what kind of values this parameter holds, then convert each.
        bool asStrings = p.type == ParamType::String || p.type == ParamType::Texture ||
                         (p.type == ParamType::Spectrum && values[0].kind == Token::Kind::String);
        for (const Token& v : values) {
            p.valueLine.push_back(v.line);
            p.valueCol.push_back(v.col);
            if (p.type == ParamType::Bool) {
                // pbrt-v4 takes bare or quoted true/false.
                if (v.text == "true" || v.text == "false") {
                    p.bools.push_back(v.text == "true");
                    continue;
                }
                failAt(v, "expected true or false for " + subject + ", got " + v.describe());
            }
            if (asStrings) {
                if (v.kind != Token::Kind::String)
                    failAt(v, "expected a string for " + subject + ", got " + v.describe());
                p.strings.push_back(v.text);
                continue;
            }
            if (v.kind != Token::Kind::Word || !looksNumeric(v.text))
                failAt(v, "expected a number for " + subject + ", got " + v.describe());
            if (p.type == ParamType::Integer) {
                long long n = 0;
                NumberStatus s = parseInteger(v.text, INT_MIN, INT_MAX, n);
                if (s == NumberStatus::OutOfRange)
                    failAt(v, "integer " + v.text + " is out of range for " + subject);
                if (s != NumberStatus::Ok) {
                    double x = 0.0;
                    if (parseDouble(v.text, x) == NumberStatus::Malformed)
                        failAt(v, "malformed number \"" + v.text + "\" for " + subject);
                    failAt(v, "\"" + v.text + "\" is not an integer (" + subject + " is integer)");
                }
                p.numbers.push_back(double(n));
                continue;
            }
            double x = 0.0;
            NumberStatus s = parseDouble(v.text, x);
            if (s == NumberStatus::Malformed) failAt(v, "malformed number \"" + v.text + "\" for " + subject);
            // Values become floats; converting a double beyond float range is undefined.
            if (s == NumberStatus::OutOfRange || std::fabs(x) > double(FLT_MAX))
                failAt(v, "number " + v.text + " is out of range for " + subject);
            p.numbers.push_back(x);
        }

        // Counts that the type alone decides.
        const size_t n = values.size();
        auto countError = [&](const std::string& what) {
            failAt(decl, subject + " (" + p.typeName + ") needs " + what + ", got " + std::to_string(n));
        };
        if (p.type == ParamType::Rgb && n != 3) countError("exactly 3 values");
        if (p.type == ParamType::Blackbody && n != 1) countError("exactly 1 value (a temperature in kelvin)");
        if (isNumericType(p.type) && n % itemSize(p.type) != 0)
            countError("a multiple of " + std::to_string(itemSize(p.type)) + " values");
        if (p.type == ParamType::Spectrum && !asStrings && n % 2 != 0)
            countError("lambda/value pairs (an even number of values)");
        list.params_.push_back(std::move(p));
    }
    return list;
}

// --- Lookups -------------------------------------------------------------------------------------

const Param* ParamList::find(const std::string& name) const {
    for (const Param& p : params_)
        if (p.name == name) return &p;
    return nullptr;
}

Param* ParamList::lookup(const std::string& name, std::initializer_list<ParamType> types,
                         const char* expected) {
    for (Param& p : params_) {
        if (p.name != name) continue;
        for (ParamType t : types)
            if (p.type == t) {
                p.used = true;
                return &p;
            }
        throw SceneError(p.loc, describe(p) + " must be " + expected + ", got " + p.typeName);
    }
    return nullptr;
}

void ParamList::requireSingle(const Param& p, size_t perItem) const {
    if (p.valueCount() != perItem) {
        std::string want = perItem == 1 ? "1 value" : std::to_string(perItem) + " values";
        throw SceneError(p.loc, describe(p) + " takes " + want + ", got " + std::to_string(p.valueCount()));
    }
}

std::optional<float> ParamList::getFloat(const std::string& name) {
    const Param* p = lookup(name, {ParamType::Float}, "float");
    if (!p) return std::nullopt;
    requireSingle(*p, 1);
    return float(p->numbers[0]);
}

std::optional<int> ParamList::getInt(const std::string& name) {
    const Param* p = lookup(name, {ParamType::Integer}, "integer");
    if (!p) return std::nullopt;
    requireSingle(*p, 1);
    return int(p->numbers[0]);  // exact: parsing checked the int range
}

std::optional<bool> ParamList::getBool(const std::string& name) {
    const Param* p = lookup(name, {ParamType::Bool}, "bool");
    if (!p) return std::nullopt;
    requireSingle(*p, 1);
    return p->bools[0] != 0;
}

std::optional<std::string> ParamList::getString(const std::string& name) {
    const Param* p = lookup(name, {ParamType::String}, "string");
    if (!p) return std::nullopt;
    requireSingle(*p, 1);
    return p->strings[0];
}

std::optional<glm::vec3> ParamList::getPoint3(const std::string& name) {
    const Param* p = lookup(name, {ParamType::Point3}, "point3");
    if (!p) return std::nullopt;
    requireSingle(*p, 3);
    return glm::vec3(float(p->numbers[0]), float(p->numbers[1]), float(p->numbers[2]));
}

std::optional<std::string> ParamList::getTexture(const std::string& name) {
    const Param* p = lookup(name, {ParamType::Texture}, "texture");
    if (!p) return std::nullopt;
    requireSingle(*p, 1);
    return p->strings[0];
}

const Param* ParamList::getArray(const std::string& name, ParamType type) {
    return lookup(name, {type}, paramTypeName(type));
}

std::optional<glm::vec3> ParamList::getSpectrum(const std::string& name, SpectrumUse use) {
    const Param* p = lookup(name, {ParamType::Rgb, ParamType::Spectrum, ParamType::Blackbody},
                            "rgb, spectrum or blackbody");
    if (!p) return std::nullopt;
    const std::string subject = describe(*p);
    auto checkRange = [&](double v, size_t valueIndex) {
        // pbrt-v4 refuses negative spectra, and albedos above 1.
        if (v < 0.0) throw SceneError(p->valueLoc(valueIndex), subject + " has a negative value");
        if (use == SpectrumUse::Albedo && v > 1.0)
            throw SceneError(p->valueLoc(valueIndex), subject + " is a reflectance and has a value > 1");
    };

    switch (p->type) {
    case ParamType::Rgb: {
        for (size_t i = 0; i < 3; ++i) checkRange(p->numbers[i], i);
        return glm::vec3(float(p->numbers[0]), float(p->numbers[1]), float(p->numbers[2]));
    }
    case ParamType::Blackbody: {
        double t = p->numbers[0];
        if (!(t > 0.0)) throw SceneError(p->valueLoc(0), subject + ": blackbody temperature must be > 0 K");
        return blackbodyRGB(t);
    }
    default: break;
    }

    // "spectrum": a name, or lambda/value pairs.
    if (!p->strings.empty()) {
        requireSingle(*p, 1);
        std::optional<glm::vec3> rgb = namedSpectrumRGB(p->strings[0]);
        if (!rgb)
            throw SceneError(p->valueLoc(0), "unknown named spectrum \"" + p->strings[0] + "\" for " +
                                                 subject + " (known: " + namedSpectrumNames() + ")");
        for (int c = 0; c < 3; ++c) checkRange((*rgb)[c], 0);
        return rgb;
    }
    std::vector<double> lambda, value;
    for (size_t i = 0; i + 1 < p->numbers.size(); i += 2) {
        if (!lambda.empty() && !(p->numbers[i] > lambda.back()))
            throw SceneError(p->valueLoc(i), subject + ": wavelengths must be strictly increasing");
        checkRange(p->numbers[i + 1], i + 1);
        lambda.push_back(p->numbers[i]);
        value.push_back(p->numbers[i + 1]);
    }
    return sampledSpectrumToRGB(lambda, value);
}

void ParamList::reject(const std::string& name, const std::string& message) const {
    if (const Param* p = find(name)) throw SceneError(p->loc, message + " (" + describe(*p) + ")");
}

void ParamList::fail(const std::string& name, const std::string& message) const {
    const Param* p = find(name);
    throw SceneError(p ? p->loc : SourceLoc{}, message);
}

void ParamList::checkAllUsed() const {
    for (const Param& p : params_)
        if (!p.used) throw SceneError(p.loc, "unknown parameter \"" + p.name + "\" for " + context_);
}

}  // namespace kettle
