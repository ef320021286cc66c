# Writes OUT: data/refiner/paraphrases.tsv (IN) as a C++ string, so the
# intent classifier trains on the committed corpus with no file at run time.
# The text goes in 8000-character raw literals (ISO C++ only promises 65536
# per literal; -Wpedantic says so).
file(READ ${IN} text)
string(LENGTH "${text}" n)
set(body "// Generated from ${IN} by src/embed_corpus.cmake; edit that file instead.\n")
string(APPEND body "#include <string>\n#include <string_view>\nnamespace scadas::embedded {\n")
string(APPEND body "std::string_view ParaphraseCorpus() {\n  static const char* const kChunks[] = {\n")
set(pos 0)
while(pos LESS n)
  string(SUBSTRING "${text}" ${pos} 8000 chunk)
  string(APPEND body "    R\"SCADAS_CORPUS(${chunk})SCADAS_CORPUS\",\n")
  math(EXPR pos "${pos} + 8000")
endwhile()
string(APPEND body "  };\n  static const std::string k = [] {\n    std::string s;\n")
string(APPEND body "    for (const char* c : kChunks) s += c;\n    return s;\n  }();\n  return k;\n}\n")
string(APPEND body "}  // namespace scadas::embedded\n")
file(WRITE ${OUT}.tmp "${body}")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.tmp ${OUT})
