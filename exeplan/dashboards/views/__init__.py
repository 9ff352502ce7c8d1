"""The dashboard's pages, one Streamlit script each (run by ``st.navigation`` in ``app.py``)."""
