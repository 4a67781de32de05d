# Writes a C++ source that holds the text of INPUT as a string constant named SYMBOL in namespace mmrel.
file(READ "${INPUT}" content)
file(WRITE "${OUTPUT}" "// Generated from ${INPUT}; do not edit.\n#include <string_view>\nnamespace mmrel {\nextern const std::string_view ${SYMBOL};\nconst std::string_view ${SYMBOL} = R\"mmrel_embed(${content})mmrel_embed\";\n}  // namespace mmrel\n")
