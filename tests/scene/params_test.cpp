// Parameter lists: declarations, value kinds and counts, typed lookups and their errors.
#include "scene/params.h"
#include "scene/spectrum.h"

#include <gtest/gtest.h>
#include "scene_error_matchers.h"

#include <algorithm>
#include <string>

namespace kettle {
namespace {

ParamList parse(const std::string& text, const std::string& context = "Shape \"test\"") {
    TokenStream ts;
    ts.push(text, "p.pbrt");
    return ParamList::parse(ts, context);
}

// Succeeds if `f` throws a SceneError at `where` whose message contains `part`.
template <typename F>
::testing::AssertionResult throwsAt(F f, const std::string& where, const std::string& part) {
    return test::throwsSceneErrorAt(f, where, part);
}

TEST(Params, StopsAtFirstNonString) {
    TokenStream ts;
    ts.push("\"float a\" 1 \"integer b\" [2 3] Translate 1 2 3", "p.pbrt");
    ParamList ps = ParamList::parse(ts, "X");
    ASSERT_EQ(ps.params().size(), 2u);
    EXPECT_EQ(ts.next()->text, "Translate");
}

TEST(Params, ScalarAndBracketedValues) {
    ParamList ps = parse("\"float a\" 1.5 \"float b\" [ 2.5 ] \"integer n\" -3 \"string s\" \"hi\" "
                         "\"string t\" [\"x\"] \"bool yes\" true \"bool no\" [false] \"bool q\" \"true\"");
    EXPECT_EQ(ps.getFloat("a", 0.0f), 1.5f);
    EXPECT_EQ(ps.getFloat("b", 0.0f), 2.5f);
    EXPECT_EQ(ps.getInt("n", 0), -3);
    EXPECT_EQ(ps.getString("s", ""), "hi");
    EXPECT_EQ(ps.getString("t", ""), "x");
    EXPECT_TRUE(ps.getBool("yes", false));
    EXPECT_FALSE(ps.getBool("no", true));
    EXPECT_TRUE(ps.getBool("q", false));  // quoted bools are accepted, as pbrt-v4 does
    ps.checkAllUsed();
}

TEST(Params, DefaultsWhenAbsent) {
    ParamList ps = parse("");
    EXPECT_EQ(ps.getFloat("x", 3.0f), 3.0f);
    EXPECT_EQ(ps.getInt("n", 7), 7);
    EXPECT_FALSE(ps.getPoint3("p").has_value());
    EXPECT_FALSE(ps.getSpectrum("s", SpectrumUse::Albedo).has_value());
    ps.checkAllUsed();
}

TEST(Params, ArrayTypesAndNormal3Alias) {
    ParamList ps = parse("\"point3 P\" [0 0 0 1 1 1] \"normal3 N\" [0 0 1 0 0 1] \"normal M\" [1 0 0] "
                         "\"point2 uv\" [0 0 1 1] \"vector3 v\" [1 2 3] \"vector2 w\" [1 2]");
    const Param* P = ps.getArray("P", ParamType::Point3);
    ASSERT_NE(P, nullptr);
    EXPECT_EQ(P->numbers.size(), 6u);
    EXPECT_NE(ps.getArray("N", ParamType::Normal), nullptr);
    EXPECT_NE(ps.getArray("M", ParamType::Normal), nullptr);
    EXPECT_NE(ps.getArray("uv", ParamType::Point2), nullptr);
    EXPECT_NE(ps.getArray("v", ParamType::Vector3), nullptr);
    EXPECT_NE(ps.getArray("w", ParamType::Vector2), nullptr);
    ps.checkAllUsed();
}

TEST(Params, ValueLocations) {
    ParamList ps = parse("\"integer indices\" [0 1\n   2]");
    const Param* p = ps.getArray("indices", ParamType::Integer);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->loc.str(), "p.pbrt:1:1");
    EXPECT_EQ(p->valueLoc(0).str(), "p.pbrt:1:20");
    EXPECT_EQ(p->valueLoc(2).str(), "p.pbrt:2:4");
}

TEST(Params, Point3) {
    ParamList ps = parse("\"point3 from\" [1 2 3]");
    EXPECT_EQ(*ps.getPoint3("from"), glm::vec3(1, 2, 3));
}

TEST(Params, SpectrumKinds) {
    ParamList ps = parse("\"rgb a\" [0.1 0.2 0.3] \"spectrum b\" \"metal-Au-eta\" \"spectrum c\" [300 0.5 800 0.5] "
                         "\"blackbody d\" 5000");
    EXPECT_EQ(*ps.getSpectrum("a", SpectrumUse::Albedo), glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(*ps.getSpectrum("b", SpectrumUse::Unbounded), glm::vec3(0.143119f, 0.374957f, 1.44248f));
    glm::vec3 c = *ps.getSpectrum("c", SpectrumUse::Albedo);
    EXPECT_NEAR(c.r, 0.5f, 1e-6f);
    EXPECT_NEAR(c.g, 0.5f, 1e-6f);
    EXPECT_NEAR(c.b, 0.5f, 1e-6f);
    glm::vec3 d = *ps.getSpectrum("d", SpectrumUse::Illuminant);
    EXPECT_FLOAT_EQ(std::max({d.r, d.g, d.b}), 1.0f);
    ps.checkAllUsed();
}

// --- Declaration and value errors ----------------------------------------------------------------

TEST(Params, MalformedDeclaration) {
    EXPECT_TRUE(throwsAt([] { parse("\"floatradius\" 1"); }, "p.pbrt:1:1", "malformed parameter declaration"));
    EXPECT_TRUE(throwsAt([] { parse("\"float a b\" 1"); }, "p.pbrt:1:1", "expected \"type name\""));
}

TEST(Params, UnknownType) {
    EXPECT_TRUE(throwsAt([] { parse("\"colour Kd\" [1 1 1]"); }, "p.pbrt:1:1", "unknown parameter type \"colour\""));
}

TEST(Params, TextureType) {
    ParamList ps = parse("  \"texture reflectance\" \"checks\" \"texture b\" [\"x\" \"y\"]");
    EXPECT_EQ(ps.getTexture("reflectance"), std::optional<std::string>("checks"));
    EXPECT_EQ(ps.getTexture("missing"), std::nullopt);
    EXPECT_TRUE(throwsAt([&] { ps.getTexture("b"); }, "p.pbrt:1:34", "takes 1 value, got 2"));
    EXPECT_TRUE(throwsAt([&] { ps.getFloat("reflectance"); }, "p.pbrt:1:3", "must be float, got texture"));
    EXPECT_TRUE(throwsAt([] { parse("\"texture c\" 1"); }, "p.pbrt:1:13", "expected a string"));
}

TEST(Params, DuplicateName) {
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" 1 \"float a\" 2"); }, "p.pbrt:1:13", "given more than once"));
}

TEST(Params, MissingValue) {
    EXPECT_TRUE(throwsAt([] { parse("\"float a\""); }, "p.pbrt:1:1", "missing value for parameter \"a\""));
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" Translate"); }, "p.pbrt:1:11", "missing value"));
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" ]"); }, "p.pbrt:1:11", "unexpected \"]\""));
}

TEST(Params, EmptyBrackets) {
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" [ ]"); }, "p.pbrt:1:11", "has no values"));
}

TEST(Params, UnterminatedBracket) {
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" [ 1 2"); }, "p.pbrt:1:11", "unterminated \"[\""));
}

TEST(Params, NestedBracket) {
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" [ 1 [ 2 ] ]"); }, "p.pbrt:1:15", "unexpected \"[\""));
}

TEST(Params, IntegerGivenFloat) {
    EXPECT_TRUE(throwsAt([] { parse("\"integer n\" [1 1.5]"); }, "p.pbrt:1:16", "\"1.5\" is not an integer"));
    EXPECT_TRUE(throwsAt([] { parse("\"integer n\" 1e3"); }, "p.pbrt:1:13", "is not an integer"));
}

TEST(Params, IntegerOverflow) {
    EXPECT_TRUE(throwsAt([] { parse("\"integer n\" 2147483648"); }, "p.pbrt:1:13", "out of range"));
    EXPECT_TRUE(throwsAt([] { parse("\"integer n\" -99999999999999999999999"); }, "p.pbrt:1:13", "out of range"));
    EXPECT_EQ(parse("\"integer n\" -2147483648").getInt("n", 0), -2147483647 - 1);
}

TEST(Params, FloatOutOfRange) {
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" 1e39"); }, "p.pbrt:1:11", "out of range"));
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" -1e400"); }, "p.pbrt:1:11", "out of range"));
}

TEST(Params, MalformedNumber) {
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" [1 2..3]"); }, "p.pbrt:1:14", "malformed number \"2..3\""));
    EXPECT_TRUE(throwsAt([] { parse("\"integer a\" [1 2x]"); }, "p.pbrt:1:16", "malformed number"));
}

TEST(Params, StringWhereNumberExpected) {
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" \"one\""); }, "p.pbrt:1:11", "expected a number"));
    EXPECT_TRUE(throwsAt([] { parse("\"float a\" [1 true]"); }, "p.pbrt:1:14", "expected a number"));
}

TEST(Params, NumberWhereStringExpected) {
    EXPECT_TRUE(throwsAt([] { parse("\"string s\" 1"); }, "p.pbrt:1:12", "expected a string"));
}

TEST(Params, BadBool) {
    EXPECT_TRUE(throwsAt([] { parse("\"bool b\" 1"); }, "p.pbrt:1:10", "expected true or false"));
    EXPECT_TRUE(throwsAt([] { parse("\"bool b\" \"yes\""); }, "p.pbrt:1:10", "expected true or false"));
}

TEST(Params, CountChecks) {
    EXPECT_TRUE(throwsAt([] { parse("\"point3 P\" [0 0 0 1]"); }, "p.pbrt:1:1", "a multiple of 3 values, got 4"));
    EXPECT_TRUE(throwsAt([] { parse("\"point2 uv\" [0 0 1]"); }, "p.pbrt:1:1", "a multiple of 2 values"));
    EXPECT_TRUE(throwsAt([] { parse("\"normal N\" [0 1]"); }, "p.pbrt:1:1", "a multiple of 3 values"));
    EXPECT_TRUE(throwsAt([] { parse("\"rgb c\" [1 1 1 1 1 1]"); }, "p.pbrt:1:1", "exactly 3 values, got 6"));
    EXPECT_TRUE(throwsAt([] { parse("\"rgb c\" [1 1]"); }, "p.pbrt:1:1", "exactly 3 values, got 2"));
    EXPECT_TRUE(throwsAt([] { parse("\"blackbody c\" [3000 1]"); }, "p.pbrt:1:1", "exactly 1 value"));
    EXPECT_TRUE(throwsAt([] { parse("\"spectrum c\" [400 1 500]"); }, "p.pbrt:1:1", "lambda/value pairs"));
}

// --- Lookup errors -------------------------------------------------------------------------------

TEST(Params, WrongTypeNamesParameterAndTypes) {
    ParamList ps = parse("  \"string fov\" \"wide\"", "Camera \"perspective\"");
    EXPECT_TRUE(throwsAt([&] { ps.getFloat("fov"); }, "p.pbrt:1:3",
                         "parameter \"fov\" of Camera \"perspective\" must be float, got string"));
}

TEST(Params, WrongTypeForSpectrum) {
    ParamList ps = parse("\"float reflectance\" 0.5", "Material \"diffuse\"");
    EXPECT_TRUE(throwsAt([&] { ps.getSpectrum("reflectance", SpectrumUse::Albedo); }, "p.pbrt:1:1",
                         "must be rgb, spectrum or blackbody, got float"));
}

TEST(Params, SingleValueGetterRejectsArrays) {
    ParamList ps = parse("\"float fov\" [30 40]", "Camera \"perspective\"");
    EXPECT_TRUE(throwsAt([&] { ps.getFloat("fov"); }, "p.pbrt:1:1", "takes 1 value, got 2"));
    ParamList ps2 = parse("\"point3 from\" [0 0 0 1 1 1]");
    EXPECT_TRUE(throwsAt([&] { ps2.getPoint3("from"); }, "p.pbrt:1:1", "takes 3 values, got 6"));
}

TEST(Params, UnknownParameter) {
    ParamList ps = parse("\"float roughness\" 0.1\n   \"float roughnes\" 0.2", "Material \"conductor\"");
    ps.getFloat("roughness");
    EXPECT_TRUE(throwsAt([&] { ps.checkAllUsed(); }, "p.pbrt:2:4",
                         "unknown parameter \"roughnes\" for Material \"conductor\""));
}

TEST(Params, Reject) {
    ParamList ps = parse("\"string normalmap\" \"n.png\"", "Material \"diffuse\"");
    EXPECT_TRUE(throwsAt([&] { ps.reject("normalmap", "normal maps are not supported yet"); }, "p.pbrt:1:1",
                         "normal maps are not supported yet"));
    ps.reject("absent", "never thrown");
}

TEST(Params, NegativeRgbIsAnError) {
    ParamList ps = parse("\"rgb L\" [1 -1 1]", "LightSource \"infinite\"");
    EXPECT_TRUE(throwsAt([&] { ps.getSpectrum("L", SpectrumUse::Illuminant); }, "p.pbrt:1:12", "negative value"));
}

TEST(Params, AlbedoAboveOneIsAnError) {
    ParamList ps = parse("\"rgb reflectance\" [0.5 1.5 0.5]", "Material \"diffuse\"");
    EXPECT_TRUE(throwsAt([&] { ps.getSpectrum("reflectance", SpectrumUse::Albedo); }, "p.pbrt:1:24", "value > 1"));
    // The same value is fine for an unbounded quantity.
    ParamList ps2 = parse("\"rgb eta\" [0.5 1.5 0.5]");
    EXPECT_EQ(ps2.getSpectrum("eta", SpectrumUse::Unbounded)->g, 1.5f);
}

TEST(Params, UnknownNamedSpectrumListsKnownNames) {
    ParamList ps = parse("\"spectrum eta\" \"metal-Xx-eta\"", "Material \"conductor\"");
    EXPECT_TRUE(throwsAt([&] { ps.getSpectrum("eta", SpectrumUse::Unbounded); }, "p.pbrt:1:16",
                         "unknown named spectrum \"metal-Xx-eta\""));
    try {
        ps.getSpectrum("eta", SpectrumUse::Unbounded);
    } catch (const SceneError& e) {
        for (const char* n : {"metal-Ag-eta", "metal-Al-k", "metal-Au-eta", "metal-Cu-k"})
            EXPECT_NE(e.message().find(n), std::string::npos) << n;
    }
}

TEST(Params, NamedSpectrumTakesOneName) {
    ParamList ps = parse("\"spectrum eta\" [\"metal-Cu-eta\" \"metal-Au-eta\"]");
    EXPECT_TRUE(throwsAt([&] { ps.getSpectrum("eta", SpectrumUse::Unbounded); }, "p.pbrt:1:1", "takes 1 value"));
}

TEST(Params, SampledSpectrumWavelengthsMustIncrease) {
    ParamList ps = parse("\"spectrum k\" [500 1 400 2]");
    EXPECT_TRUE(throwsAt([&] { ps.getSpectrum("k", SpectrumUse::Unbounded); }, "p.pbrt:1:21", "strictly increasing"));
}

TEST(Params, SampledSpectrumNegativeValue) {
    ParamList ps = parse("\"spectrum k\" [400 1 500 -2]");
    EXPECT_TRUE(throwsAt([&] { ps.getSpectrum("k", SpectrumUse::Unbounded); }, "p.pbrt:1:25", "negative value"));
}

TEST(Params, BlackbodyTemperatureMustBePositive) {
    ParamList ps = parse("\"blackbody I\" 0");
    EXPECT_TRUE(throwsAt([&] { ps.getSpectrum("I", SpectrumUse::Illuminant); }, "p.pbrt:1:15", "must be > 0 K"));
}

}  // namespace
}  // namespace kettle
