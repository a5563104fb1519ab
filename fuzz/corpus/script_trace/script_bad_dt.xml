<runscript name="bad"><use aircraft="c172x"/><run start="0" end="1e9" dt="10"/></runscript>
