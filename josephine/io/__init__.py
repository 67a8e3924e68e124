"""Reading and writing case files: field files, time directories, function-object output."""
