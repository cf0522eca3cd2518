// Lexer for the pbrt-v4 scene format: splits one file's text into identifiers, numbers, quoted
// strings (escapes resolved) and brackets, each with its 1-based line and column; skips comments.
#pragma once

#include <optional>
#include <string>

#include "scene/params.h"

namespace tessera {

enum class TokenKind {
    kIdentifier,  ///< a bare word: directive names, bare true/false
    kNumber,      ///< integer or floating point, optional sign, fraction and exponent
    kString,      ///< a double-quoted string; `text` holds it unquoted with escapes resolved
    kLBracket,    ///< [
    kRBracket,    ///< ]
    kEnd,         ///< end of the file
};

struct Token {
    TokenKind kind = TokenKind::kEnd;
    std::string text;     ///< the token as written (unescaped contents for strings)
    double number = 0.0;  ///< value of a kNumber token
    FileLoc loc;          ///< first character of the token (the opening quote for strings)
};

/// "identifier", "number", "string", "[", "]" or "end of file" (for messages).
const char* token_kind_name(TokenKind kind);
/// How a token reads in a message: `string "abc"`, `number 1.5`, `"["`, `end of file`, ...
std::string describe_token(const Token& t);

/// Lexes one file. Not thread-safe; one instance per file being read.
class Tokenizer {
  public:
    /// Lexes `text`; `filename` is only used for locations.
    Tokenizer(std::string text, std::string filename);
    /// Reads `path`; SceneError (naming the path) when it cannot be read.
    static Tokenizer from_file(const std::string& path);

    /// The next token, kEnd at (and after) the end. SceneError for an unterminated string (at
    /// the opening quote), an invalid escape or a malformed number.
    Token next();
    /// The token next() would return, without consuming it.
    const Token& peek();
    const std::string& filename() const { return file_; }

  private:
    Token lex();
    char cur() const { return text_[pos_]; }
    void advance();

    std::string text_, file_;
    size_t pos_ = 0;
    int line_ = 1, col_ = 1;
    std::optional<Token> peeked_;
};

}  // namespace tessera
