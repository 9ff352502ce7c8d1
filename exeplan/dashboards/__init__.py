"""Dashboards: a Streamlit app over every stage (a face: it holds no logic of its own)."""
