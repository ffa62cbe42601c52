//! `write_data`. OWNER: setup helper (it mirrors read_data's formats).
