// Tokenizer and number parsing: pbrt-v4 token rules, locations, escapes, malformed strings.
#include "scene/tokenizer.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace kettle {
namespace {

const std::string kFile = "tok.pbrt";

std::vector<Token> tokenize(const std::string& text) {
    Tokenizer tz(text, &kFile);
    std::vector<Token> out;
    while (std::optional<Token> t = tz.next()) out.push_back(*t);
    return out;
}

// The error a text gives, as "loc|message".
std::string errorOf(const std::string& text) {
    try {
        tokenize(text);
    } catch (const SceneError& e) {
        return e.loc().str() + "|" + e.message();
    }
    return "no error";
}

TEST(Tokenizer, SplitsWordsStringsAndBrackets) {
    std::vector<Token> t = tokenize("Shape \"sphere\" \"float radius\" [2.5]");
    ASSERT_EQ(t.size(), 6u);
    EXPECT_EQ(t[0].kind, Token::Kind::Word);
    EXPECT_EQ(t[0].text, "Shape");
    EXPECT_EQ(t[1].kind, Token::Kind::String);
    EXPECT_EQ(t[1].text, "sphere");
    EXPECT_EQ(t[2].text, "float radius");
    EXPECT_EQ(t[3].kind, Token::Kind::LBracket);
    EXPECT_EQ(t[4].kind, Token::Kind::Word);
    EXPECT_EQ(t[4].text, "2.5");
    EXPECT_EQ(t[5].kind, Token::Kind::RBracket);
}

TEST(Tokenizer, BracketsNeedNoSpaces) {
    std::vector<Token> t = tokenize("[1 2][3]\"a\"b");
    ASSERT_EQ(t.size(), 9u);
    EXPECT_EQ(t[0].text, "[");
    EXPECT_EQ(t[1].text, "1");
    EXPECT_EQ(t[2].text, "2");
    EXPECT_EQ(t[3].text, "]");
    EXPECT_EQ(t[4].text, "[");
    EXPECT_EQ(t[5].text, "3");
    EXPECT_EQ(t[6].kind, Token::Kind::RBracket);
    EXPECT_EQ(t[7].kind, Token::Kind::String);
    EXPECT_EQ(t[8].text, "b");
}

TEST(Tokenizer, WordEndsAtQuote) {
    std::vector<Token> t = tokenize("abc\"def\"");
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].text, "abc");
    EXPECT_EQ(t[1].text, "def");
}

TEST(Tokenizer, CommentsRunToEndOfLine) {
    std::vector<Token> t = tokenize("A # comment \"not a string\" [\nB#also\n# whole line\nC");
    ASSERT_EQ(t.size(), 3u);
    EXPECT_EQ(t[0].text, "A");
    EXPECT_EQ(t[1].text, "B#also");  // pbrt-v4: '#' inside a word does not start a comment
    EXPECT_EQ(t[2].text, "C");
    EXPECT_EQ(t[2].line, 4);
}

TEST(Tokenizer, HashInsideStringIsNotAComment) {
    std::vector<Token> t = tokenize("\"a # b\" c");
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].text, "a # b");
}

TEST(Tokenizer, LocationsAreOneBased) {
    std::vector<Token> t = tokenize("A\n  B \"c\"\r\n\tD");
    ASSERT_EQ(t.size(), 4u);
    EXPECT_EQ(t[0].loc().str(), "tok.pbrt:1:1");
    EXPECT_EQ(t[1].loc().str(), "tok.pbrt:2:3");
    EXPECT_EQ(t[2].loc().str(), "tok.pbrt:2:5");
    EXPECT_EQ(t[3].loc().str(), "tok.pbrt:3:2");
}

TEST(Tokenizer, LocationAfterEscapesCountsSourceColumns) {
    std::vector<Token> t = tokenize("\"a\\tb\" X");
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[1].col, 8);
}

TEST(Tokenizer, Escapes) {
    std::vector<Token> t = tokenize(R"("a\nb\tc\\d\"e\'f\rg\bh\fi")");
    ASSERT_EQ(t.size(), 1u);
    EXPECT_EQ(t[0].text, std::string("a\nb\tc\\d\"e'f\rg\bh\fi"));
}

TEST(Tokenizer, EmptyStringAndEmptyInput) {
    std::vector<Token> t = tokenize("\"\"");
    ASSERT_EQ(t.size(), 1u);
    EXPECT_EQ(t[0].text, "");
    EXPECT_TRUE(tokenize("").empty());
    EXPECT_TRUE(tokenize("  \n # only a comment").empty());
}

TEST(Tokenizer, SkipsUtf8ByteOrderMark) {
    std::vector<Token> t = tokenize("\xEF\xBB\xBFWorldBegin");
    ASSERT_EQ(t.size(), 1u);
    EXPECT_EQ(t[0].text, "WorldBegin");
}

TEST(Tokenizer, UnterminatedStringIsAnError) {
    EXPECT_EQ(errorOf("A \"abc"), "tok.pbrt:1:3|unterminated string");
    EXPECT_EQ(errorOf("\"abc\\"), "tok.pbrt:1:1|unterminated string");
}

TEST(Tokenizer, NewlineInStringIsAnError) {
    std::string e = errorOf("X\n  \"abc\ndef\"");
    EXPECT_EQ(e.substr(0, e.find('|')), "tok.pbrt:2:3");
    EXPECT_NE(e.find("newline in string"), std::string::npos);
}

TEST(Tokenizer, UnknownEscapeIsAnError) {
    std::string e = errorOf("\"ab\\q\"");
    EXPECT_EQ(e.substr(0, e.find('|')), "tok.pbrt:1:4");
    EXPECT_NE(e.find("unknown escape sequence \"\\q\""), std::string::npos);
}

TEST(Tokenizer, PeekDoesNotConsume) {
    Tokenizer tz("A B", &kFile);
    ASSERT_NE(tz.peek(), nullptr);
    EXPECT_EQ(tz.peek()->text, "A");
    EXPECT_EQ(tz.next()->text, "A");
    EXPECT_EQ(tz.next()->text, "B");
    EXPECT_EQ(tz.peek(), nullptr);
    EXPECT_FALSE(tz.next().has_value());
}

TEST(TokenStream, IncludedFileContinuesIntoIncluder) {
    TokenStream ts;
    ts.push("A B", "main.pbrt");
    EXPECT_EQ(ts.next()->text, "A");
    ts.push("X Y", "inc.pbrt");
    EXPECT_EQ(ts.depth(), 2u);
    Token x = *ts.next();
    EXPECT_EQ(x.loc().str(), "inc.pbrt:1:1");
    EXPECT_EQ(ts.next()->text, "Y");
    Token b = *ts.next();
    EXPECT_EQ(b.text, "B");
    EXPECT_EQ(b.loc().str(), "main.pbrt:1:3");
    EXPECT_EQ(x.loc().str(), "inc.pbrt:1:1");  // still valid after the include ended
    EXPECT_FALSE(ts.next().has_value());
}

TEST(TokenStream, EmptyIncludeIsSkipped) {
    TokenStream ts;
    ts.push("A", "main.pbrt");
    ts.push("# nothing", "inc.pbrt");
    ASSERT_NE(ts.peek(), nullptr);
    EXPECT_EQ(ts.peek()->text, "A");
}

TEST(Numbers, ParseDouble) {
    double v = 0;
    EXPECT_EQ(parseDouble("1.5", v), NumberStatus::Ok);
    EXPECT_EQ(v, 1.5);
    EXPECT_EQ(parseDouble("-2e3", v), NumberStatus::Ok);
    EXPECT_EQ(v, -2000.0);
    EXPECT_EQ(parseDouble("+.25", v), NumberStatus::Ok);
    EXPECT_EQ(v, 0.25);
    EXPECT_EQ(parseDouble("7", v), NumberStatus::Ok);
    EXPECT_EQ(v, 7.0);
    EXPECT_EQ(parseDouble("1e-400", v), NumberStatus::Ok);  // underflow is just zero
    EXPECT_EQ(v, 0.0);
    EXPECT_EQ(parseDouble("1e400", v), NumberStatus::OutOfRange);
    EXPECT_EQ(parseDouble("1.2.3", v), NumberStatus::Malformed);
    EXPECT_EQ(parseDouble("inf", v), NumberStatus::Malformed);
    EXPECT_EQ(parseDouble("nan", v), NumberStatus::Malformed);
    EXPECT_EQ(parseDouble("0x10", v), NumberStatus::Malformed);
    EXPECT_EQ(parseDouble("1f", v), NumberStatus::Malformed);
    EXPECT_EQ(parseDouble("+-1", v), NumberStatus::Malformed);
    EXPECT_EQ(parseDouble("", v), NumberStatus::Malformed);
    EXPECT_EQ(parseDouble("-", v), NumberStatus::Malformed);
}

TEST(Numbers, ParseInteger) {
    long long v = 0;
    EXPECT_EQ(parseInteger("42", 0, 100, v), NumberStatus::Ok);
    EXPECT_EQ(v, 42);
    EXPECT_EQ(parseInteger("-7", -10, 10, v), NumberStatus::Ok);
    EXPECT_EQ(v, -7);
    EXPECT_EQ(parseInteger("+3", 0, 10, v), NumberStatus::Ok);
    EXPECT_EQ(v, 3);
    EXPECT_EQ(parseInteger("101", 0, 100, v), NumberStatus::OutOfRange);
    EXPECT_EQ(parseInteger("99999999999999999999999", 0, 100, v), NumberStatus::OutOfRange);
    EXPECT_EQ(parseInteger("1.0", 0, 100, v), NumberStatus::Malformed);
    EXPECT_EQ(parseInteger("1e3", 0, 10000, v), NumberStatus::Malformed);
    EXPECT_EQ(parseInteger("--1", -10, 10, v), NumberStatus::Malformed);
    EXPECT_EQ(parseInteger("", 0, 1, v), NumberStatus::Malformed);
}

}  // namespace
}  // namespace kettle
