# Run at build time: writes OUT, a C++ source that defines headstart::embedded::NAME as the
# text of INPUT (a raw string literal), so that a page's script and style live in files of
# their own (src/render/viewer.js, viewer.css) and still ship inside the binary. The file is
# rewritten only when its text changes.
file(READ ${INPUT} HEADSTART_EMBED_TEXT)
string(FIND "${HEADSTART_EMBED_TEXT}" ")headstart_embed\"" HEADSTART_EMBED_CLASH)
if(NOT HEADSTART_EMBED_CLASH EQUAL -1)
  message(FATAL_ERROR "${INPUT} holds the text )headstart_embed\" that ends the embedding")
endif()
file(WRITE ${OUT}.new
  "// Generated from ${INPUT} by cmake/embed.cmake: edit that file, not this one.\n"
  "namespace headstart::embedded {\n"
  "extern const char* const ${NAME};\n"
  "const char* const ${NAME} = R\"headstart_embed(${HEADSTART_EMBED_TEXT})headstart_embed\";\n"
  "}  // namespace headstart::embedded\n")
file(COPY_FILE ${OUT}.new ${OUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUT}.new)
