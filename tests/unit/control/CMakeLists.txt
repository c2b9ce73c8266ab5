# The control page (label control_page): the API over a real socket, its body and
# token readers.
fabmark_test(control_page_test SOURCES control_api_test.cpp json_object_test.cpp control_token_test.cpp live_view_test.cpp
             LIBS fabmark_control fabmark_image LABELS control_page)
