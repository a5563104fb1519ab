<runscript name="s"><use aircraft="c172x" initialize="ic"/>
<run start="0" end="10" dt="0.01"><event name="seg">
<set name="bridge/segment" value="4000000000"/></event></run></runscript>
